// The slice view (Fig. 1): choose the slab normal, drag its position, set its thickness in particle
// diameters; redrawn on every change (core/render slice_view).
#pragma once
#include <QWidget>

#include "packlab/metric.hpp"
#include "packlab/render/slice_view.hpp"

class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QSlider;

namespace packlab::gui {

class VtkCanvas;

class SliceWidget : public QWidget {
    Q_OBJECT
public:
    explicit SliceWidget(QWidget* parent = nullptr);
    // The geometry chosen by the controls (axis, at, thickness, style); colours are the caller's.
    render::SliceOptions geometry() const;
    // Draws `frame`; options come from geometry() plus the colouring fields of `colors`.
    // Returns the number of particles drawn (0 with a message when the slab is empty).
    std::size_t show_frame(const Frame& frame, const render::SliceOptions& colors);
    void clear();
    VtkCanvas* canvas() const { return m_canvas; }
    QSlider* position_slider() const { return m_position; }
    QComboBox* axis_box() const { return m_axis; }
    QDoubleSpinBox* thickness_box() const { return m_thickness; }

signals:
    void geometry_changed();

protected:
    // The slice is framed for the canvas's aspect ratio: a resize draws it again.
    bool eventFilter(QObject* watched, QEvent* event) override;

private:
    const Frame* m_frame = nullptr;  // what is drawn (owned by the open document)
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
