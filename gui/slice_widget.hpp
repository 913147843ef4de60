// The slice view (Fig. 1): choose the slab normal, drag its position, set its thickness in particle
// diameters; redrawn on every change (core/render slice_view). A click picks the particle drawn on
// top there, as in the 3D view; the picked one is outlined in both.
#pragma once
#include <QWidget>
#include <memory>
#include <vtkSmartPointer.h>

#include "packlab/metric.hpp"
#include "packlab/render/slice_view.hpp"
#include "slice_export.hpp"

class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QSlider;
class QToolButton;
class vtkActor;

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
    // drawn_geometry() with the view's colouring: what an export draws.
    render::SliceOptions export_options() const;
    // Draws `frame`; options come from geometry() plus the colouring fields of `colors`.
    // Returns the number of particles drawn (0 with a message when the slab is empty). The same
    // frame drawn again (a slider, the thickness, a resize) keeps the user's pan and zoom.
    std::size_t show_frame(const Frame& frame, const render::SliceOptions& colors);
    // Frames the whole box face again (the Fit button).
    void fit_view();
    void clear();
    // The particle drawn on top under widget pixel (x, y) (y from the top), or -1; outlines it and
    // emits particle_picked.
    long pick_at(int x, int y);
    // Outlines particle `index` of the drawn frame (-1: none) without emitting: a pick in 3D.
    void show_picked(long index);
    long picked() const { return m_picked; }  // the outlined particle, or -1
    // The view as it is (slab, colours, pan and zoom, overlay) drawn again offscreen at `size` and
    // written to `png_path` (slice_export.hpp). UserError with nothing shown or a bad size.
    std::size_t export_png(const std::string& png_path, const SliceExportSize& size) const;
    // The same as SVG or PDF (by `path`'s extension), vector circles (export_slice_vector);
    // what the file shows differently from the PNG is appended to `warnings`.
    std::size_t export_vector(const std::string& path, const SliceExportSize& size, std::vector<std::string>& warnings) const;
    // The view's size in pixels (an export keeps its aspect).
    int view_width() const;
    int view_height() const;
    // What the window says about the picked particle, under the view.
    void set_info(const QString& text);
    VtkCanvas* canvas() const { return m_canvas; }
    QSlider* position_slider() const { return m_position; }
    QComboBox* axis_box() const { return m_axis; }
    QDoubleSpinBox* thickness_box() const { return m_thickness; }
    QLabel* position_label() const { return m_position_label; }
    QLabel* pick_info() const { return m_pick_info; }
    const SliceOverlay& overlay() const { return *m_overlay; }

signals:
    void geometry_changed();
    void particle_picked(long index);
    void export_requested();  // the Export button

protected:
    // The slice is framed for the canvas's aspect ratio: a resize draws it again.
    bool eventFilter(QObject* watched, QEvent* event) override;

private:
    void show_position();
    void outline_picked();  // (re)draws m_picked's outline in the current renderer

    const Frame* m_frame = nullptr;  // what is drawn (owned by the open document)
    bool m_has_scene = false;        // the canvas shows m_frame's slab (its camera is the user's)
    std::unique_ptr<SliceOverlay> m_overlay;
    QToolButton* m_fit;
    QToolButton* m_export;
    render::SliceOptions m_colors;
    VtkCanvas* m_canvas;
    QComboBox* m_axis;
    QComboBox* m_style;
    QSlider* m_position;
    QDoubleSpinBox* m_thickness;
    QLabel* m_position_label;
    QLabel* m_message;
    QLabel* m_pick_info;
    long m_picked = -1;
    vtkSmartPointer<vtkActor> m_outline;
    QPoint m_press;
};

}  // namespace packlab::gui
