// A Qt widget that shows one VTK render window, prepared as the headless canvas is (RENDERING.md):
// no multisampling, and glDepthFunc(GL_LEQUAL) before every render, without which the entries of
// VTK's legend boxes silently vanish.
#pragma once
#include <QImage>
#include <QVTKOpenGLNativeWidget.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkSmartPointer.h>

class vtkOpenGLRenderWindow;
class vtkRenderer;

namespace packlab::gui {

class VtkCanvas : public QVTKOpenGLNativeWidget {
    Q_OBJECT
public:
    explicit VtkCanvas(QWidget* parent = nullptr);
    vtkGenericOpenGLRenderWindow* render_window() const { return m_window; }
    // Removes every renderer (pipelines that add their own, e.g. panels, call this first).
    void remove_renderers();
    // Removes every renderer, then adds one that fills the window, and returns it.
    vtkRenderer* fresh_renderer();
    // Renders now (visible or not), then schedules a repaint.
    void redraw();
    // What the widget shows, as an image (renders first).
    QImage snapshot();

private:
    vtkSmartPointer<vtkGenericOpenGLRenderWindow> m_window;
};

// What every render window of the GUI needs (the canvas's and an offscreen export's): no
// multisampling, glDepthFunc(GL_LEQUAL) before every render.
void prepare_render_window(vtkOpenGLRenderWindow* window);

// The surface format every canvas needs; set as Qt's default before the QApplication exists.
void set_default_surface_format();

}  // namespace packlab::gui
