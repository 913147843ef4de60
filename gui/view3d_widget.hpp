// The 3D view of the open packing: imposter spheres (core/render view3d), rotate and zoom with the
// mouse, click a particle to pick it.
#pragma once
#include <QWidget>

#include "packlab/metric.hpp"
#include "packlab/render/view3d.hpp"

class QLabel;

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
    VtkCanvas* canvas() const { return m_canvas; }

signals:
    void particle_picked(long index);

protected:
    bool eventFilter(QObject* watched, QEvent* event) override;

private:
    VtkCanvas* m_canvas;
    QLabel* m_info;
    const Frame* m_frame = nullptr;
    QPoint m_press;
    bool m_has_scene = false;
};

}  // namespace packlab::gui
