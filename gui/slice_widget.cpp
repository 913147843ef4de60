#include "slice_widget.hpp"

#include <QComboBox>
#include <QEvent>
#include <QDoubleSpinBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QSlider>
#include <QVBoxLayout>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkInteractorStyleImage.h>
#include <vtkNew.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkRenderer.h>

#include "packlab/error.hpp"
#include "vtk_canvas.hpp"

namespace packlab::gui {

namespace {
constexpr int slider_steps = 1000;  // slider value / 1000 = slab centre as a fraction of the edge
}

SliceWidget::SliceWidget(QWidget* parent) : QWidget(parent) {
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
    m_position->setToolTip(tr("The slab centre along the normal, as a fraction of the box edge"));
    m_position_label = new QLabel("0.500", this);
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
        m_position_label->setText(QString::number(m_position->value() / double(slider_steps), 'f', 3));
        emit geometry_changed();
    };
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

bool SliceWidget::eventFilter(QObject* watched, QEvent* event) {
    if (watched == m_canvas && event->type() == QEvent::Resize && m_frame) {
        const Frame* frame = m_frame;
        const render::SliceOptions colors = m_colors;
        show_frame(*frame, colors);
    }
    return QWidget::eventFilter(watched, event);
}

std::size_t SliceWidget::show_frame(const Frame& frame, const render::SliceOptions& colors) {
    m_frame = &frame;
    if (&colors != &m_colors) m_colors = colors;
    render::SliceOptions o = geometry();
    o.color_by = colors.color_by;
    o.values = colors.values;
    o.colormap = colors.colormap;
    vtkRenderer* renderer = m_canvas->fresh_renderer();
    std::size_t drawn = 0;
    try {
        drawn = render::add_slice(renderer, frame, o);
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
    m_canvas->fresh_renderer();
    m_message->clear();
    m_canvas->redraw();
}

}  // namespace packlab::gui
