#include "slice_widget.hpp"

#include <QComboBox>
#include <QEvent>
#include <QDoubleSpinBox>
#include <QHBoxLayout>
#include <QMouseEvent>
#include <QLabel>
#include <QSlider>
#include <QToolButton>
#include <QVBoxLayout>
#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkInteractorStyleImage.h>
#include <vtkNew.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkRenderer.h>
#include <vtkRendererCollection.h>

#include "packlab/error.hpp"
#include "packlab/render/slice_view.hpp"
#include "slice_overlay.hpp"
#include "view3d_widget.hpp"
#include "vtk_canvas.hpp"

namespace packlab::gui {

namespace {
constexpr int slider_steps = 1000;  // slider value / 1000 = slab centre as a fraction of the edge
}

SliceWidget::SliceWidget(QWidget* parent) : QWidget(parent), m_overlay(std::make_unique<SliceOverlay>()) {
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(0, 0, 0, 0);
    auto* controls = new QHBoxLayout;
    m_axis = new QComboBox(this);
    m_axis->setObjectName("slice_axis");
    m_axis->addItems({"x", "y", "z"});
    m_axis->setCurrentIndex(2);
    m_axis->setToolTip(tr("The slab normal"));
    m_position = new QSlider(Qt::Horizontal, this);
    m_position->setObjectName("slice_position");
    m_position->setRange(0, slider_steps);
    m_position->setValue(slider_steps / 2);
    m_position->setToolTip(tr("The slab centre along the normal"));
    m_position_label = new QLabel(this);
    m_position_label->setObjectName("slice_position_label");
    m_thickness = new QDoubleSpinBox(this);
    m_thickness->setObjectName("slice_thickness");
    m_thickness->setRange(0.1, 100.0);
    m_thickness->setSingleStep(0.5);
    m_thickness->setValue(3.0);
    m_thickness->setSuffix(" d_S");
    m_thickness->setToolTip(tr("Slab thickness in structural particle diameters d_S = 2 r_S"));
    m_style = new QComboBox(this);
    m_style->setObjectName("slice_style");
    m_style->addItems({"spheres", "disks"});
    m_style->setToolTip(tr("Spheres, or the disks the slab cuts out of them"));
    controls->addWidget(new QLabel(tr("normal"), this));
    controls->addWidget(m_axis);
    controls->addWidget(new QLabel(tr("at"), this));
    controls->addWidget(m_position, 1);
    controls->addWidget(m_position_label);
    controls->addWidget(new QLabel(tr("thickness"), this));
    controls->addWidget(m_thickness);
    controls->addWidget(m_style);
    m_fit = new QToolButton(this);
    m_fit->setObjectName("slice_fit");
    m_fit->setText(tr("Fit"));
    m_fit->setToolTip(tr("Show the whole box face again (pan and zoom are kept otherwise)"));
    controls->addWidget(m_fit);
    m_export = new QToolButton(this);
    m_export->setObjectName("slice_export");
    m_export->setText(tr("Export..."));
    m_export->setToolTip(tr("Write this view as a PNG at a chosen width and dpi, drawn again at that size"));
    connect(m_export, &QToolButton::clicked, this, &SliceWidget::export_requested);
    controls->addWidget(m_export);
    layout->addLayout(controls);
    m_canvas = new VtkCanvas(this);
    m_canvas->setObjectName("slice_canvas");
    // 2D: pan and zoom, no rotation.
    vtkNew<vtkInteractorStyleImage> style;
    m_canvas->render_window()->GetInteractor()->SetInteractorStyle(style);
    layout->addWidget(m_canvas, 1);
    m_canvas->installEventFilter(this);
    m_message = new QLabel(this);
    m_message->setObjectName("slice_message");
    layout->addWidget(m_message);
    m_pick_info = new QLabel(tr("Click a particle to pick it."), this);
    m_pick_info->setObjectName("slice_pick_info");
    m_pick_info->setTextInteractionFlags(Qt::TextSelectableByMouse);
    m_pick_info->setWordWrap(true);
    layout->addWidget(m_pick_info);

    auto changed = [this] {
        show_position();
        emit geometry_changed();
    };
    connect(m_fit, &QToolButton::clicked, this, &SliceWidget::fit_view);
    show_position();
    connect(m_axis, qOverload<int>(&QComboBox::currentIndexChanged), this, changed);
    connect(m_style, qOverload<int>(&QComboBox::currentIndexChanged), this, changed);
    connect(m_position, &QSlider::valueChanged, this, changed);
    connect(m_thickness, qOverload<double>(&QDoubleSpinBox::valueChanged), this, changed);
}

render::SliceOptions SliceWidget::geometry() const {
    render::SliceOptions o;
    o.axis = m_axis->currentIndex();
    o.at = m_position->value() / double(slider_steps);
    o.thickness = m_thickness->value();
    o.style = m_style->currentIndex() == 1 ? render::SliceOptions::Style::disks : render::SliceOptions::Style::spheres;
    return o;
}

render::SliceOptions SliceWidget::drawn_geometry() const {
    render::SliceOptions o = geometry();
    o.scale_bar = false;
    return o;
}

bool SliceWidget::eventFilter(QObject* watched, QEvent* event) {
    // A click (press and release within a few pixels) picks; a drag pans or zooms as usual.
    if (watched == m_canvas && event->type() == QEvent::MouseButtonPress) {
        const auto* e = static_cast<QMouseEvent*>(event);
        if (e->button() == Qt::LeftButton) m_press = e->pos();
    } else if (watched == m_canvas && event->type() == QEvent::MouseButtonRelease) {
        const auto* e = static_cast<QMouseEvent*>(event);
        if (e->button() == Qt::LeftButton && (e->pos() - m_press).manhattanLength() <= 3) pick_at(e->pos().x(), e->pos().y());
    }
    if (watched == m_canvas && event->type() == QEvent::Resize && m_frame) {
        // Another aspect ratio: frame the box face for it (the slider and the other controls
        // keep the user's pan and zoom; a resize does not).
        m_has_scene = false;
        const Frame* frame = m_frame;
        const render::SliceOptions colors = m_colors;
        show_frame(*frame, colors);
    }
    return QWidget::eventFilter(watched, event);
}

SliceWidget::~SliceWidget() = default;

void SliceWidget::show_position() {
    const double at = m_position->value() / double(slider_steps);
    if (!m_frame || !(m_frame->reference_radius > 0.0)) {
        m_position_label->setText(QString::number(at, 'f', 3));
        return;
    }
    // In structural diameters and the scene's length unit, as the slab thickness is given.
    const double d_s = 2.0 * m_frame->reference_radius, L = m_frame->box_edge;
    m_position_label->setText(tr("%1 = %2 d_S (%3) of %4 d_S")
                                  .arg(m_axis->currentText())
                                  .arg(at * L / d_s, 0, 'f', 1)
                                  .arg(QString::fromStdString(render::format_length(at * L)))
                                  .arg(L / d_s, 0, 'f', 1));
}

void SliceWidget::fit_view() {
    m_has_scene = false;  // the next drawing frames the box face
    if (m_frame) show_frame(*m_frame, m_colors);
}

std::size_t SliceWidget::show_frame(const Frame& frame, const render::SliceOptions& colors) {
    // The same packing again: keep the camera the user panned and zoomed.
    vtkNew<vtkCamera> saved;
    vtkRenderer* old = m_canvas->render_window()->GetRenderers()->GetFirstRenderer();
    const bool restore = m_has_scene && m_frame == &frame && old;
    if (m_frame != &frame) {  // another packing: its indices mean other particles
        m_picked = -1;
        m_pick_info->setText(tr("Click a particle to pick it."));
    }
    if (restore) saved->DeepCopy(old->GetActiveCamera());
    m_has_scene = false;
    m_frame = &frame;
    show_position();
    if (&colors != &m_colors) m_colors = colors;
    render::SliceOptions o = drawn_geometry();  // the overlay's scale bar, fixed to the view
    o.color_by = colors.color_by;
    o.values = colors.values;
    o.colormap = colors.colormap;
    vtkRenderer* renderer = m_canvas->fresh_renderer();
    std::size_t drawn = 0;
    try {
        drawn = render::add_slice(renderer, frame, o);
        if (restore) renderer->GetActiveCamera()->DeepCopy(saved);
        m_overlay->attach(renderer, frame.reference_radius, o.axis);
        m_has_scene = true;
        outline_picked();
        m_message->setText(tr("%1 particles in the slab (periodic images included)").arg(drawn));
    } catch (const UserError& e) {
        // An empty slab is a state, not an error: say so under the view.
        m_canvas->fresh_renderer();
        m_message->setText(QString::fromStdString(e.what()));
    }
    m_canvas->redraw();
    return drawn;
}

void SliceWidget::outline_picked() {
    vtkRenderer* renderer = m_canvas->render_window()->GetRenderers()->GetFirstRenderer();
    if (m_outline && renderer) renderer->RemoveActor(m_outline);
    m_outline = nullptr;
    if (!m_has_scene || !m_frame || !renderer || m_picked < 0) return;
    render::SliceOptions o = drawn_geometry();
    m_outline = render::slice_outline(*m_frame, o, m_picked, View3DWidget::highlight_color());
    if (m_outline) renderer->AddActor(m_outline);
}

void SliceWidget::show_picked(long index) {
    m_picked = m_frame && index >= 0 && static_cast<std::size_t>(index) < m_frame->size() ? index : -1;
    outline_picked();
    m_canvas->redraw();
}

long SliceWidget::pick_at(int x, int y) {
    vtkRenderer* renderer = m_canvas->render_window()->GetRenderers()->GetFirstRenderer();
    if (!m_has_scene || !m_frame || !renderer) return -1;
    // Widget pixels (device-independent, y down) to display pixels (y up), then to the slab's
    // (u, v): the camera looks along the normal with u as world x and v as world y.
    const double ratio = m_canvas->devicePixelRatioF();
    const int* size = m_canvas->render_window()->GetSize();
    renderer->SetDisplayPoint(x * ratio, size[1] - 1 - y * ratio, 0.0);
    renderer->DisplayToWorld();
    double world[4];
    renderer->GetWorldPoint(world);
    if (world[3] == 0.0) return -1;
    const long picked = render::pick_in_slice(*m_frame, drawn_geometry(), world[0] / world[3], world[1] / world[3]);
    show_picked(picked);
    emit particle_picked(picked);
    return picked;
}

int SliceWidget::view_width() const { return m_canvas->render_window()->GetSize()[0]; }
int SliceWidget::view_height() const { return m_canvas->render_window()->GetSize()[1]; }

render::SliceOptions SliceWidget::export_options() const {
    render::SliceOptions o = drawn_geometry();
    o.color_by = m_colors.color_by;
    o.values = m_colors.values;
    o.colormap = m_colors.colormap;
    return o;
}

std::size_t SliceWidget::export_png(const std::string& png_path, const SliceExportSize& size) const {
    vtkRenderer* renderer = m_canvas->render_window()->GetRenderers()->GetFirstRenderer();
    if (!m_has_scene || !m_frame || !renderer) throw UserError("export: the slice view shows no slab");
    // The picked particle's outline is the view's, not the figure's: it is not exported.
    return export_slice_png(*m_frame, export_options(), renderer->GetActiveCamera(), view_width(), size, png_path);
}

std::size_t SliceWidget::export_vector(const std::string& path, const SliceExportSize& size,
                                       std::vector<std::string>& warnings) const {
    vtkRenderer* renderer = m_canvas->render_window()->GetRenderers()->GetFirstRenderer();
    if (!m_has_scene || !m_frame || !renderer) throw UserError("export: the slice view shows no slab");
    return export_slice_vector(*m_frame, export_options(), renderer->GetActiveCamera(), view_width(), size, path,
                               warnings);
}

void SliceWidget::set_info(const QString& text) { m_pick_info->setText(text); }

void SliceWidget::clear() {
    m_frame = nullptr;
    m_picked = -1;
    m_outline = nullptr;
    m_has_scene = false;
    m_canvas->fresh_renderer();
    m_message->clear();
    m_canvas->redraw();
}

}  // namespace packlab::gui
