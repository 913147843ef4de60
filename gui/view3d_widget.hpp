// The 3D view of the open packing: imposter spheres (core/render view3d), rotate and zoom with the
// mouse, click a particle to pick it (it is outlined); the default camera fits the whole box,
// Reset and the six axis buttons look at it again, a triad in the corner shows x, y, z. A packing of
// more than detail_limit() particles is drawn with fewer spheres while the camera moves.
#pragma once
#include <QWidget>
#include <vtkSmartPointer.h>

#include "packlab/metric.hpp"
#include "packlab/render/style.hpp"
#include "packlab/render/view3d.hpp"

class QLabel;
class QTimer;
class vtkActor;
class vtkRenderer;

namespace packlab::gui {

class VtkCanvas;

class View3DWidget : public QWidget {
    Q_OBJECT
public:
    explicit View3DWidget(QWidget* parent = nullptr);
    // Shows `frame` with `options`; keep_camera keeps the user's view (a recolouring), otherwise
    // the camera is reset to the default view of the box. UserError from the pipeline propagates.
    void show_frame(const Frame& frame, const render::View3DOptions& options, bool keep_camera);
    void clear();
    // The particle under widget pixel (x, y) (y from the top), or -1; emits particle_picked.
    long pick_at(int x, int y);
    void set_info(const QString& text);
    // The default view of the whole box (Reset).
    void reset_view();
    // Looks along +axis (sign > 0) or -axis at the whole box (the ±x/±y/±z buttons).
    void view_along(int axis, int sign);
    long picked() const { return m_picked; }  // the highlighted particle, or -1
    // Outlines particle `index` of the shown frame (-1: none) without emitting: a pick in the slice.
    void show_picked(long index);
    // The picked particle's outline colour: in no palette or colour map.
    static render::Rgb highlight_color() { return {1.0, 0.0, 1.0}; }
    VtkCanvas* canvas() const { return m_canvas; }
    // Level of detail: above this many particles a drag or a wheel step draws
    // every k-th sphere only (render::view3d_coarse_spheres), all of them once the camera has
    // been still for settle_ms. Takes effect at the next show_frame.
    static constexpr std::size_t default_detail_limit = 50000;
    static constexpr int settle_ms = 250;
    void set_detail_limit(std::size_t limit) { m_detail_limit = limit; }
    std::size_t detail_limit() const { return m_detail_limit; }
    // The spheres drawn now (fewer while the camera moves), 0 with nothing shown.
    std::size_t spheres_shown() const;

signals:
    void particle_picked(long index);

protected:
    bool eventFilter(QObject* watched, QEvent* event) override;

private:
    void highlight(long index);
    void start_moving();  // the interactor style starts an interaction: the coarse spheres
    void stop_moving();   // it ends one: all spheres after settle_ms
    void add_triad(vtkRenderer* scene);
    double fill_x() const;  // how much of the width the box may take (the colour bar takes the right)

    VtkCanvas* m_canvas;
    QLabel* m_info;
    const Frame* m_frame = nullptr;
    QPoint m_press;
    bool m_has_scene = false;
    bool m_color_bar = false;
    long m_picked = -1;
    vtkSmartPointer<vtkActor> m_highlight;
    vtkSmartPointer<vtkActor> m_coarse;  // null when the packing is small enough
    std::size_t m_detail_limit = default_detail_limit;
    QTimer* m_settle;
    double m_default_direction[3] = {0.0, 1.0, 0.0}, m_default_up[3] = {0.0, 0.0, 1.0};
};

}  // namespace packlab::gui
