#include "slice_export.hpp"

#include <fmt/format.h>
#include <vtkCamera.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkOpenGLRenderWindow.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkRendererCollection.h>
#include <vtkWindowToImageFilter.h>

#include <cmath>
#include <optional>

#include "packlab/error.hpp"
#include "packlab/packing.hpp"
#include "packlab/render/image_file.hpp"
#include "packlab/render/slice_figure.hpp"
#include "slice_overlay.hpp"
#include "vtk_canvas.hpp"

namespace packlab::gui {

namespace {
// A window of its own, offscreen, at the export's size, with one renderer: the view's window
// keeps the widget's size.
vtkSmartPointer<vtkRenderWindow> offscreen_window(const SliceExportSize& size) {
    vtkSmartPointer<vtkRenderWindow> window = vtkSmartPointer<vtkRenderWindow>::New();
    if (auto* gl = vtkOpenGLRenderWindow::SafeDownCast(window)) prepare_render_window(gl);
    window->SetOffScreenRendering(1);
    window->SetSize(size.width, size.height);
    vtkNew<vtkRenderer> renderer;
    window->AddRenderer(renderer);
    return window;
}
}  // namespace

SliceExportSize slice_export_size(double width, const std::string& unit, double dpi, int view_width, int view_height) {
    if (unit != "px" || dpi > 0.0) render::check_dpi(dpi);
    SliceExportSize size;
    size.width = render::pixels_for_length(width, unit, dpi);
    size.dpi = dpi;
    if (view_width < 1 || view_height < 1) throw UserError("export: the slice view has no size yet");
    const double height = static_cast<double>(size.width) * view_height / view_width;
    size.height = height >= 1e9 ? 1000000000 : std::max(1, static_cast<int>(std::lround(height)));
    render::check_image_size(size.width, size.height);
    return size;
}

std::size_t export_slice_png(const Frame& frame, const render::SliceOptions& options, vtkCamera* camera,
                             int view_width, const SliceExportSize& size, const std::string& png_path) {
    render::check_image_size(size.width, size.height);
    const vtkSmartPointer<vtkRenderWindow> window = offscreen_window(size);
    vtkRenderer* renderer = window->GetRenderers()->GetFirstRenderer();
    const std::size_t drawn = render::add_slice(renderer, frame, options);
    // The view's pan and zoom: the height follows the view's aspect, so the same world rectangle.
    if (camera) renderer->GetActiveCamera()->DeepCopy(camera);
    SliceOverlay overlay;
    overlay.attach(renderer, frame.reference_radius, options.axis, double(size.width) / std::max(1, view_width));
    window->Render();
    vtkNew<vtkWindowToImageFilter> grab;
    grab->SetInput(window);
    grab->SetInputBufferTypeToRGB();
    grab->ReadFrontBufferOff();
    grab->Update();
    int dims[3];
    grab->GetOutput()->GetDimensions(dims);
    if (dims[0] != size.width || dims[1] != size.height)
        throw UserError(fmt::format("export: the offscreen render gave {}x{} pixels for {}x{}", dims[0], dims[1],
                                    size.width, size.height));
    write_file_atomically(png_path, render::png_bytes(grab->GetOutput(), size.dpi));
    return drawn;
}

std::size_t export_slice_vector(const Frame& frame, const render::SliceOptions& options, vtkCamera* camera,
                                int view_width, const SliceExportSize& size, const std::string& path,
                                std::vector<std::string>& warnings) {
    const auto format = render::vector_format_of(path);
    if (!format) throw UserError(fmt::format("export: {}: a vector export is written as *.svg or *.pdf", path));
    render::check_image_size(size.width, size.height);
    // The world rectangle the view's camera shows (parallel, along the slab normal, u right, v up),
    // at the export's aspect, which is the view's.
    std::optional<render::SliceRect> view;
    if (camera) {
        double focal[3];
        camera->GetFocalPoint(focal);
        const double half_v = camera->GetParallelScale(), half_u = half_v * size.width / size.height;
        view = render::SliceRect{focal[0] - half_u, focal[0] + half_u, focal[1] - half_v, focal[1] + half_v};
    }
    render::SliceFigure slice = render::slice_figure(frame, options, size.width, size.height, size.dpi, view);
    // The overlay lays itself out in a renderer of the export's size through its camera, as for
    // the PNG; nothing is rendered.
    const vtkSmartPointer<vtkRenderWindow> window = offscreen_window(size);
    vtkRenderer* renderer = window->GetRenderers()->GetFirstRenderer();
    if (camera) renderer->GetActiveCamera()->DeepCopy(camera);
    else render::add_slice(renderer, frame, options);
    {
        SliceOverlay overlay;
        overlay.attach(renderer, frame.reference_radius, options.axis, double(size.width) / std::max(1, view_width));
        overlay.append_to(slice.figure);
    }
    warnings.insert(warnings.end(), slice.warnings.begin(), slice.warnings.end());
    write_file_atomically(path, render::vector_bytes(slice.figure, *format, &warnings));
    return slice.drawn;
}

}  // namespace packlab::gui
