// OSMesa context + vtkGenericOpenGLRenderWindow, following docs RENDERING.md step by step.
#include "offscreen.hpp"

#include <GL/gl.h>
#include <fmt/format.h>
#include <vtkImageData.h>
#include <vtkPointData.h>
#include <vtkRenderWindow.h>
#include <vtkUnsignedCharArray.h>
#include <vtkWindowToImageFilter.h>

#include <cstring>

#include "packlab/error.hpp"
#include "packlab/packing.hpp"

extern "C" int packlab_glx_shim_present(void);

namespace packlab::headless {

OffscreenCanvas::OffscreenCanvas(int width, int height) : m_width(width), m_height(height) {
    check_image_size(width, height);
    // Without this reference the shim could be dropped by a linker that ignores --no-as-needed;
    // without the shim GLEW cannot load GL from OSMesa and VTK crashes.
    if (packlab_glx_shim_present() != 1) throw std::runtime_error("the GLX shim is not loaded");
    const int attribs[] = {OSMESA_FORMAT,
                           OSMESA_RGBA,
                           OSMESA_DEPTH_BITS,
                           24,
                           OSMESA_STENCIL_BITS,
                           8,
                           OSMESA_ACCUM_BITS,
                           0,
                           OSMESA_PROFILE,
                           OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION,
                           3,
                           OSMESA_CONTEXT_MINOR_VERSION,
                           2,
                           0};
    m_context = OSMesaCreateContextAttribs(attribs, nullptr);
    if (m_context == nullptr)
        throw std::runtime_error("OSMesa could not create an OpenGL 3.2 core-profile context (libOSMesa)");
    m_buffer.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 4, 0);
    if (!OSMesaMakeCurrent(m_context, m_buffer.data(), GL_UNSIGNED_BYTE, width, height)) {
        OSMesaDestroyContext(m_context);
        throw std::runtime_error(fmt::format("OSMesa could not make a {}x{} context current", width, height));
    }
    // A fresh context has GL_LESS; the generic window inherits it and legend entries then vanish.
    glDepthFunc(GL_LEQUAL);

    m_window = vtkSmartPointer<vtkGenericOpenGLRenderWindow>::New();
    m_window->SetIsDirect(1);
    m_window->SetSupportsOpenGL(1);
    m_window->SetIsCurrent(true);
    m_window->SetReadyForRendering(true);
    m_window->SetOffScreenRendering(1);
    m_window->SetMultiSamples(0);  // VTK's default 8x MSAA costs ~25x on llvmpipe
    m_window->SetSize(width, height);
}

OffscreenCanvas::~OffscreenCanvas() {
    if (m_window) {
        // Release VTK's GL resources while their context still exists.
        OSMesaMakeCurrent(m_context, m_buffer.data(), GL_UNSIGNED_BYTE, m_width, m_height);
        m_window->Finalize();
        m_window = nullptr;
    }
    if (m_context != nullptr) OSMesaDestroyContext(m_context);
}

vtkRenderWindow* OffscreenCanvas::window() { return m_window; }

namespace {

vtkSmartPointer<vtkImageData> grab(vtkGenericOpenGLRenderWindow* window) {
    window->Render();
    auto grabber = vtkSmartPointer<vtkWindowToImageFilter>::New();
    grabber->SetInput(window);
    grabber->ShouldRerenderOff();
    grabber->SetInputBufferTypeToRGB();
    grabber->ReadFrontBufferOff();
    grabber->Update();
    vtkSmartPointer<vtkImageData> image = grabber->GetOutput();
    return image;
}

}  // namespace

std::vector<unsigned char> OffscreenCanvas::pixels() {
    OSMesaMakeCurrent(m_context, m_buffer.data(), GL_UNSIGNED_BYTE, m_width, m_height);
    const vtkSmartPointer<vtkImageData> image = grab(m_window);
    int dims[3];
    image->GetDimensions(dims);
    auto* scalars = vtkUnsignedCharArray::SafeDownCast(image->GetPointData()->GetScalars());
    if (scalars == nullptr || dims[0] != m_width || dims[1] != m_height || scalars->GetNumberOfComponents() != 3)
        throw std::runtime_error(fmt::format("offscreen read-back gave a {}x{} image for a {}x{} canvas", dims[0],
                                             dims[1], m_width, m_height));
    const std::size_t row = static_cast<std::size_t>(m_width) * 3;
    std::vector<unsigned char> out(row * static_cast<std::size_t>(m_height));
    const unsigned char* src = scalars->GetPointer(0);
    for (int y = 0; y < m_height; ++y)  // VTK's row 0 is the bottom one
        std::memcpy(out.data() + static_cast<std::size_t>(y) * row,
                    src + static_cast<std::size_t>(m_height - 1 - y) * row, row);
    return out;
}

std::string OffscreenCanvas::png_bytes(double dpi) {
    OSMesaMakeCurrent(m_context, m_buffer.data(), GL_UNSIGNED_BYTE, m_width, m_height);
    const vtkSmartPointer<vtkImageData> image = grab(m_window);
    return render::png_bytes(image, dpi);
}

void OffscreenCanvas::write_png(const std::string& path, double dpi) { write_file_atomically(path, png_bytes(dpi)); }

}  // namespace packlab::headless
