#include "view3d_widget.hpp"

#include <QLabel>
#include <QMouseEvent>
#include <QVBoxLayout>
#include <vtkCamera.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkNew.h>
#include <vtkRenderer.h>
#include <vtkRendererCollection.h>

#include "vtk_canvas.hpp"

namespace packlab::gui {

View3DWidget::View3DWidget(QWidget* parent) : QWidget(parent) {
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(0, 0, 0, 0);
    m_canvas = new VtkCanvas(this);
    m_canvas->setObjectName("view3d_canvas");
    m_info = new QLabel(tr("Open a packing (File > Open). Drag to rotate, wheel to zoom, click a particle to pick it."), this);
    m_info->setObjectName("pick_info");
    m_info->setTextInteractionFlags(Qt::TextSelectableByMouse);
    m_info->setWordWrap(true);
    layout->addWidget(m_canvas, 1);
    layout->addWidget(m_info);
    m_canvas->installEventFilter(this);
}

void View3DWidget::show_frame(const Frame& frame, const render::View3DOptions& options, bool keep_camera) {
    vtkNew<vtkCamera> saved;
    vtkRenderer* old = m_canvas->render_window()->GetRenderers()->GetFirstRenderer();
    const bool restore = keep_camera && m_has_scene && old;
    if (restore) saved->DeepCopy(old->GetActiveCamera());
    vtkRenderer* renderer = m_canvas->fresh_renderer();
    m_frame = nullptr;
    m_has_scene = false;
    render::add_view3d(renderer, frame, options);
    if (restore) renderer->GetActiveCamera()->DeepCopy(saved);
    m_frame = &frame;
    m_has_scene = true;
    m_canvas->redraw();
}

void View3DWidget::clear() {
    m_canvas->fresh_renderer();
    m_frame = nullptr;
    m_has_scene = false;
    m_canvas->redraw();
}

void View3DWidget::set_info(const QString& text) { m_info->setText(text); }

long View3DWidget::pick_at(int x, int y) {
    vtkRenderer* renderer = m_canvas->render_window()->GetRenderers()->GetFirstRenderer();
    if (!m_frame || !renderer) return -1;
    // Widget pixels (device-independent, y down) to the render window's display pixels (y up).
    const double ratio = m_canvas->devicePixelRatioF();
    const int* size = m_canvas->render_window()->GetSize();
    const double dx = x * ratio, dy = size[1] - 1 - y * ratio;
    double near_point[4], far_point[4];
    renderer->SetDisplayPoint(dx, dy, 0.0);
    renderer->DisplayToWorld();
    renderer->GetWorldPoint(near_point);
    renderer->SetDisplayPoint(dx, dy, 1.0);
    renderer->DisplayToWorld();
    renderer->GetWorldPoint(far_point);
    if (near_point[3] == 0.0 || far_point[3] == 0.0) return -1;
    double origin[3], direction[3];
    for (int k = 0; k < 3; ++k) {
        origin[k] = near_point[k] / near_point[3];
        direction[k] = far_point[k] / far_point[3] - origin[k];
    }
    const long picked = render::pick_particle(*m_frame, origin, direction);
    emit particle_picked(picked);
    return picked;
}

bool View3DWidget::eventFilter(QObject* watched, QEvent* event) {
    if (watched == m_canvas) {
        // A click (press and release within a few pixels) picks; a drag rotates as usual.
        if (event->type() == QEvent::MouseButtonPress) {
            const auto* e = static_cast<QMouseEvent*>(event);
            if (e->button() == Qt::LeftButton) m_press = e->pos();
        } else if (event->type() == QEvent::MouseButtonRelease) {
            const auto* e = static_cast<QMouseEvent*>(event);
            if (e->button() == Qt::LeftButton && (e->pos() - m_press).manhattanLength() <= 3) pick_at(e->pos().x(), e->pos().y());
        }
    }
    return QWidget::eventFilter(watched, event);
}

}  // namespace packlab::gui
