#include "view3d_widget.hpp"

#include <QHBoxLayout>
#include <QLabel>
#include <QMouseEvent>
#include <QTimer>
#include <QToolButton>
#include <QVBoxLayout>
#include <vtkActor.h>
#include <vtkAxesActor.h>
#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkCaptionActor2D.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkMapper.h>
#include <vtkPolyData.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkNew.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkRendererCollection.h>
#include <vtkSphereSource.h>
#include <vtkTextProperty.h>

#include <cmath>

#include "view3d_camera.hpp"
#include "vtk_canvas.hpp"

namespace packlab::gui {

namespace {
constexpr double fill_y_default = 0.9;  // the box's corners within 90 % of the view's half-height
// Before every render of the scene: the triad's camera looks the same way, at the origin.
void sync_triad(vtkObject* caller, unsigned long, void* client, void*) {
    auto* scene = static_cast<vtkRenderer*>(caller);
    auto* triad = static_cast<vtkRenderer*>(client);
    vtkCamera* from = scene->GetActiveCamera();
    vtkCamera* to = triad->GetActiveCamera();
    double dop[3];
    from->GetDirectionOfProjection(dop);
    to->SetFocalPoint(0.0, 0.0, 0.0);
    to->SetPosition(-4.0 * dop[0], -4.0 * dop[1], -4.0 * dop[2]);
    to->SetViewUp(from->GetViewUp());
    triad->ResetCamera();
    to->Zoom(1.4);  // ResetCamera leaves room for the whole bounding sphere: the axes fill the corner
}
}  // namespace

View3DWidget::View3DWidget(QWidget* parent) : QWidget(parent) {
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(0, 0, 0, 0);
    auto* buttons = new QHBoxLayout;
    buttons->setContentsMargins(4, 2, 4, 0);
    auto add_button = [&](const QString& text, const QString& name, const QString& tip, auto action) {
        auto* b = new QToolButton(this);
        b->setText(text);
        b->setObjectName(name);
        b->setToolTip(tip);
        connect(b, &QToolButton::clicked, this, action);
        buttons->addWidget(b);
    };
    add_button(tr("Reset view"), "view_reset", tr("The default view of the whole box"), [this] { reset_view(); });
    static const char* axis_names[3] = {"x", "y", "z"};
    for (int axis = 0; axis < 3; ++axis)
        for (int sign : {+1, -1}) {
            const QString name = QString("%1%2").arg(sign > 0 ? "+" : "-").arg(axis_names[axis]);
            add_button(name, "view_" + name, tr("Look along %1 at the whole box").arg(name),
                       [this, axis, sign] { view_along(axis, sign); });
        }
    buttons->addStretch(1);
    layout->addLayout(buttons);
    m_canvas = new VtkCanvas(this);
    m_canvas->setObjectName("view3d_canvas");
    m_info = new QLabel(tr("Open a packing (File > Open). Drag to rotate, wheel to zoom, click a particle to pick it."), this);
    m_info->setObjectName("pick_info");
    m_info->setTextInteractionFlags(Qt::TextSelectableByMouse);
    m_info->setWordWrap(true);
    layout->addWidget(m_canvas, 1);
    layout->addWidget(m_info);
    m_canvas->installEventFilter(this);
    // Rotate and zoom with the trackball camera (what the default style switch picks), set here so
    // that its start and end of interaction can be observed for the level of detail.
    vtkNew<vtkInteractorStyleTrackballCamera> style;
    auto on = [](vtkObject*, unsigned long event, void* self, void*) {
        auto* view = static_cast<View3DWidget*>(self);
        if (event == vtkCommand::StartInteractionEvent) view->start_moving();
        else view->stop_moving();
    };
    for (unsigned long event : {vtkCommand::StartInteractionEvent, vtkCommand::EndInteractionEvent}) {
        vtkNew<vtkCallbackCommand> callback;
        callback->SetCallback(on);
        callback->SetClientData(this);
        style->AddObserver(event, callback);
    }
    m_canvas->render_window()->GetInteractor()->SetInteractorStyle(style);
    m_settle = new QTimer(this);
    m_settle->setSingleShot(true);
    m_settle->setInterval(settle_ms);
    connect(m_settle, &QTimer::timeout, this, [this] {
        vtkActor* full = render::view3d_spheres(m_canvas->render_window()->GetRenderers()->GetFirstRenderer());
        if (!m_coarse || !full) return;
        full->VisibilityOn();
        m_coarse->VisibilityOff();
        m_canvas->redraw();
    });
}

void View3DWidget::start_moving() {
    vtkActor* full = render::view3d_spheres(m_canvas->render_window()->GetRenderers()->GetFirstRenderer());
    if (!m_coarse || !full) return;
    m_settle->stop();
    full->VisibilityOff();
    m_coarse->VisibilityOn();
}

void View3DWidget::stop_moving() {
    if (m_coarse) m_settle->start();
}

std::size_t View3DWidget::spheres_shown() const {
    vtkRenderer* renderer = m_canvas->render_window()->GetRenderers()->GetFirstRenderer();
    vtkActor* full = m_has_scene ? render::view3d_spheres(renderer) : nullptr;
    vtkActor* shown = m_coarse && m_coarse->GetVisibility() ? m_coarse.Get() : full;
    if (!shown || !shown->GetVisibility()) return 0;
    auto* data = vtkPolyData::SafeDownCast(shown->GetMapper()->GetInput());
    return data ? static_cast<std::size_t>(data->GetNumberOfPoints()) : 0;
}

void View3DWidget::show_frame(const Frame& frame, const render::View3DOptions& options, bool keep_camera) {
    vtkNew<vtkCamera> saved;
    vtkRenderer* old = m_canvas->render_window()->GetRenderers()->GetFirstRenderer();
    const bool restore = keep_camera && m_has_scene && old;
    if (restore) saved->DeepCopy(old->GetActiveCamera());
    vtkRenderer* renderer = m_canvas->fresh_renderer();
    m_has_scene = false;
    const bool same_frame = m_frame == &frame;
    m_frame = nullptr;
    render::add_view3d(renderer, frame, options);
    m_settle->stop();
    m_coarse = render::view3d_coarse_spheres(frame, options, m_detail_limit);
    if (m_coarse) {
        m_coarse->VisibilityOff();
        renderer->AddActor(m_coarse);
    }
    m_color_bar = options.color_by != "species" && options.color_bar;
    vtkCamera* cam = renderer->GetActiveCamera();
    // The default view's direction, as the pipeline set it, for Reset.
    cam->GetDirectionOfProjection(m_default_direction);
    cam->GetViewUp(m_default_up);
    if (restore) cam->DeepCopy(saved);
    else fit_box(renderer, frame.box_edge, fill_x(), fill_y_default);
    add_triad(renderer);
    m_frame = &frame;
    m_has_scene = true;
    m_highlight = nullptr;
    // A recolouring keeps the picked particle; another packing (or a new view of it) drops it.
    if (restore && same_frame && m_picked >= 0) highlight(m_picked);
    else m_picked = -1;
    m_canvas->redraw();
}

double View3DWidget::fill_x() const {
    // The colour bar takes view x in [0.68, 0.96] (render::add_view3d puts it at 0.84-0.98 of the
    // width): the box stays left of it.
    return m_color_bar ? 0.62 : 0.9;
}

void View3DWidget::reset_view() {
    vtkRenderer* renderer = m_canvas->render_window()->GetRenderers()->GetFirstRenderer();
    if (!m_frame || !renderer) return;
    look_at_box(renderer, m_frame->box_edge, m_default_direction, m_default_up, fill_x(), fill_y_default);
    m_canvas->redraw();
}

void View3DWidget::view_along(int axis, int sign) {
    vtkRenderer* renderer = m_canvas->render_window()->GetRenderers()->GetFirstRenderer();
    if (!m_frame || !renderer || axis < 0 || axis > 2) return;
    double direction[3] = {0.0, 0.0, 0.0}, up[3] = {0.0, 0.0, 1.0};
    direction[axis] = sign > 0 ? 1.0 : -1.0;
    if (axis == 2) up[2] = 0.0, up[1] = 1.0;  // looking along z: y up
    look_at_box(renderer, m_frame->box_edge, direction, up, fill_x(), fill_y_default);
    m_canvas->redraw();
}

void View3DWidget::add_triad(vtkRenderer* scene) {
    vtkGenericOpenGLRenderWindow* window = m_canvas->render_window();
    window->SetNumberOfLayers(2);
    vtkNew<vtkRenderer> triad;
    triad->SetLayer(1);
    triad->InteractiveOff();
    // A square in the bottom-left corner, about 90 px.
    const int* size = window->GetSize();
    const double side = 90.0;
    triad->SetViewport(0.0, 0.0, std::min(1.0, side / std::max(1, size[0])), std::min(1.0, side / std::max(1, size[1])));
    vtkNew<vtkAxesActor> axes;
    axes->SetXAxisLabelText("x");
    axes->SetYAxisLabelText("y");
    axes->SetZAxisLabelText("z");
    axes->SetShaftTypeToLine();
    // x red, y green, z blue, as in OVITO and ParaView.
    const double rgb[3][3] = {{0.85, 0.1, 0.1}, {0.1, 0.7, 0.1}, {0.1, 0.2, 0.9}};
    vtkProperty* shafts[3] = {axes->GetXAxisShaftProperty(), axes->GetYAxisShaftProperty(), axes->GetZAxisShaftProperty()};
    vtkProperty* tips[3] = {axes->GetXAxisTipProperty(), axes->GetYAxisTipProperty(), axes->GetZAxisTipProperty()};
    for (int k = 0; k < 3; ++k) {
        shafts[k]->SetColor(rgb[k][0], rgb[k][1], rgb[k][2]);
        shafts[k]->SetLineWidth(2.5f);
        tips[k]->SetColor(rgb[k][0], rgb[k][1], rgb[k][2]);
    }
    for (vtkCaptionActor2D* c : {axes->GetXAxisCaptionActor2D(), axes->GetYAxisCaptionActor2D(), axes->GetZAxisCaptionActor2D()}) {
        c->GetCaptionTextProperty()->SetColor(0.1, 0.1, 0.1);
        c->GetCaptionTextProperty()->ShadowOff();
        c->GetCaptionTextProperty()->ItalicOff();
    }
    triad->AddActor(axes);
    window->AddRenderer(triad);
    vtkNew<vtkCallbackCommand> sync;
    sync->SetCallback(sync_triad);
    sync->SetClientData(triad.Get());
    scene->AddObserver(vtkCommand::StartEvent, sync);
}

void View3DWidget::highlight(long index) {
    vtkRenderer* renderer = m_canvas->render_window()->GetRenderers()->GetFirstRenderer();
    if (!renderer || !m_frame) return;
    if (m_highlight) renderer->RemoveActor(m_highlight);
    m_highlight = nullptr;
    m_picked = index;
    if (index < 0) return;
    const auto i = static_cast<std::size_t>(index);
    // A wire cage a little larger than the sphere: visible over it and its neighbours.
    vtkNew<vtkSphereSource> cage;
    cage->SetCenter(m_frame->x[i], m_frame->y[i], m_frame->z[i]);
    cage->SetRadius(1.15 * m_frame->radius[i]);
    cage->SetThetaResolution(16);
    cage->SetPhiResolution(12);
    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputConnection(cage->GetOutputPort());
    m_highlight = vtkSmartPointer<vtkActor>::New();
    m_highlight->SetMapper(mapper);
    const render::Rgb c = highlight_color();
    m_highlight->GetProperty()->SetColor(c[0], c[1], c[2]);
    m_highlight->GetProperty()->SetRepresentationToWireframe();
    m_highlight->GetProperty()->LightingOff();
    m_highlight->GetProperty()->SetLineWidth(2.0f);
    renderer->AddActor(m_highlight);
}

void View3DWidget::show_picked(long index) {
    if (!m_frame) return;
    highlight(index >= 0 && static_cast<std::size_t>(index) < m_frame->size() ? index : -1);
    m_canvas->redraw();
}

void View3DWidget::clear() {
    m_canvas->fresh_renderer();
    m_coarse = nullptr;
    m_settle->stop();
    m_frame = nullptr;
    m_highlight = nullptr;
    m_picked = -1;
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
    highlight(picked);
    m_canvas->redraw();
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
