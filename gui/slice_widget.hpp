// The slice view (Fig. 1): choose the slab normal, drag its position, set its thickness in particle
// diameters; redrawn on every change (core/render slice_view).
#pragma once
#include <QWidget>
#include <memory>

#include "packlab/metric.hpp"
#include "packlab/render/slice_view.hpp"

class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QSlider;
class QToolButton;

namespace packlab::gui {

class SliceOverlay;
class VtkCanvas;

class SliceWidget : public QWidget {
    Q_OBJECT
public:
    explicit SliceWidget(QWidget* parent = nullptr);
    ~SliceWidget() override;
    // The geometry chosen by the controls (axis, at, thickness, style); colours are the caller's.
    render::SliceOptions geometry() const;
    // geometry() as this view draws it: without the box's own scale bar (the overlay's replaces
    // it), which changes the margins and so where each particle lands.
    render::SliceOptions drawn_geometry() const;
    // Draws `frame`; options come from geometry() plus the colouring fields of `colors`.
    // Returns the number of particles drawn (0 with a message when the slab is empty). The same
    // frame drawn again (a slider, the thickness, a resize) keeps the user's pan and zoom.
    std::size_t show_frame(const Frame& frame, const render::SliceOptions& colors);
    // Frames the whole box face again (the Fit button).
    void fit_view();
    void clear();
    VtkCanvas* canvas() const { return m_canvas; }
    QSlider* position_slider() const { return m_position; }
    QComboBox* axis_box() const { return m_axis; }
    QDoubleSpinBox* thickness_box() const { return m_thickness; }
    QLabel* position_label() const { return m_position_label; }
    const SliceOverlay& overlay() const { return *m_overlay; }

signals:
    void geometry_changed();

protected:
    // The slice is framed for the canvas's aspect ratio: a resize draws it again.
    bool eventFilter(QObject* watched, QEvent* event) override;

private:
    void show_position();

    const Frame* m_frame = nullptr;  // what is drawn (owned by the open document)
    bool m_has_scene = false;        // the canvas shows m_frame's slab (its camera is the user's)
    std::unique_ptr<SliceOverlay> m_overlay;
    QToolButton* m_fit;
    render::SliceOptions m_colors;
    VtkCanvas* m_canvas;
    QComboBox* m_axis;
    QComboBox* m_style;
    QSlider* m_position;
    QDoubleSpinBox* m_thickness;
    QLabel* m_position_label;
    QLabel* m_message;
};

}  // namespace packlab::gui
