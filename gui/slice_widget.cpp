#include "slice_widget.hpp"

#include <QComboBox>
#include <QEvent>
#include <QDoubleSpinBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QSlider>
#include <QToolButton>
#include <QVBoxLayout>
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
        m_message->setText(tr("%1 particles in the slab (periodic images included)").arg(drawn));
    } catch (const UserError& e) {
        // An empty slab is a state, not an error: say so under the view.
        m_canvas->fresh_renderer();
        m_message->setText(QString::fromStdString(e.what()));
    }
    m_canvas->redraw();
    return drawn;
}

void SliceWidget::clear() {
    m_frame = nullptr;
    m_has_scene = false;
    m_canvas->fresh_renderer();
    m_message->clear();
    m_canvas->redraw();
}

}  // namespace packlab::gui
