#include "vtk_canvas.hpp"

#include <vtkCallbackCommand.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkOpenGLState.h>
#include <vtkRenderer.h>
#include <vtkRendererCollection.h>

#include <QSurfaceFormat>

namespace packlab::gui {

namespace {
// GL_LEQUAL from the OpenGL headers; glew.h (which VTK's would bring) cannot follow Qt's gl.h.
constexpr unsigned int gl_lequal = 0x0203;

void depth_func_lequal(vtkObject* caller, unsigned long, void*, void*) {
    auto* window = static_cast<vtkOpenGLRenderWindow*>(caller);
    if (window->GetState()) window->GetState()->vtkglDepthFunc(gl_lequal);
}
}  // namespace

void prepare_render_window(vtkOpenGLRenderWindow* window) {
    window->SetMultiSamples(0);  // 8x MSAA costs 25x the time on llvmpipe (RENDERING.md)
    vtkNew<vtkCallbackCommand> fix;
    fix->SetCallback(depth_func_lequal);
    window->AddObserver(vtkCommand::StartEvent, fix);
}

VtkCanvas::VtkCanvas(QWidget* parent) : QVTKOpenGLNativeWidget(parent) {
    m_window = vtkSmartPointer<vtkGenericOpenGLRenderWindow>::New();
    prepare_render_window(m_window);
    setRenderWindow(m_window);
    setMinimumSize(200, 200);
}

void VtkCanvas::remove_renderers() {
    vtkRendererCollection* renderers = m_window->GetRenderers();
    while (renderers->GetNumberOfItems() > 0) m_window->RemoveRenderer(renderers->GetFirstRenderer());
}

vtkRenderer* VtkCanvas::fresh_renderer() {
    remove_renderers();
    // Pipelines frame their cameras for the window's aspect ratio: give the window the widget's
    // size now (Qt tells VTK only at the next paint, after a resize or a tab switch).
    const double ratio = devicePixelRatioF();
    if (width() > 0 && height() > 0)
        m_window->SetSize(static_cast<int>(width() * ratio), static_cast<int>(height() * ratio));
    vtkNew<vtkRenderer> renderer;
    m_window->AddRenderer(renderer);
    return renderer;  // held by the window
}

void VtkCanvas::redraw() {
    // Also while hidden (another tab): the widget shows what VTK last rendered into its frame
    // buffer when it comes back, and does not render by itself. Before the widget's GL context
    // exists the window is not ready and Render() returns at once.
    m_window->Render();
    update();
}

QImage VtkCanvas::snapshot() {
    m_window->Render();
    return grabFramebuffer();
}

void set_default_surface_format() {
    QSurfaceFormat format = QVTKOpenGLNativeWidget::defaultFormat();
    format.setSamples(0);
    QSurfaceFormat::setDefaultFormat(format);
}

}  // namespace packlab::gui
