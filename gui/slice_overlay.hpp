// What the slice view draws fixed to the view, not to the box (as OVITO does): the scale bar,
// whose length follows the zoom, and the in-plane axes. Both sit on a light backing, bottom left.
#pragma once
#include <QString>
#include <QStringList>
#include <vtkSmartPointer.h>
#include <vtkWeakPointer.h>

#include "packlab/render/vector_figure.hpp"

class vtkActor2D;
class vtkCallbackCommand;
class vtkObject;
class vtkPolyData;
class vtkRenderer;
class vtkTextActor;

namespace packlab::gui {

class SliceOverlay {
public:
    SliceOverlay() = default;
    ~SliceOverlay();
    SliceOverlay(const SliceOverlay&) = delete;
    SliceOverlay& operator=(const SliceOverlay&) = delete;

    // Adds the overlay to `renderer` (a parallel-projection slice along `axis`) and re-measures
    // the bar before every render, from the camera's zoom. Detaches from the previous renderer.
    // `scale` multiplies its pixel sizes (margins, arrows, text, lines): an export `scale` times
    // wider than the view looks like the view.
    void attach(vtkRenderer* renderer, double reference_radius, int axis, double scale = 1.0);

    QString scale_text() const { return m_text; }  // what the bar says now ("5 d_S = 2.5 um")
    // The bar in display pixels (y from the bottom): from x0 to x1 at height y.
    int bar_x0() const { return m_x0; }
    int bar_x1() const { return m_x1; }
    int bar_y() const { return m_y; }
    QStringList axis_labels() const { return m_axes; }  // the in-plane axes: {right, up}

    // The overlay as it stands (after attach or a render) as vector shapes on a figure of the
    // renderer's pixels: the backing, the bar and axis arrows, their labels (slice export as SVG/PDF).
    void append_to(render::Figure& figure) const;

private:
    static void before_render(vtkObject* caller, unsigned long event, void* self, void* data);
    void update();

    vtkWeakPointer<vtkRenderer> m_renderer;
    vtkSmartPointer<vtkCallbackCommand> m_callback;
    unsigned long m_tag = 0;
    vtkSmartPointer<vtkPolyData> m_backing, m_lines;
    vtkSmartPointer<vtkTextActor> m_bar_label, m_u_label, m_v_label;
    double m_reference_radius = 0.0;
    double m_scale = 1.0;
    QString m_text;
    QStringList m_axes;
    int m_x0 = 0, m_x1 = 0, m_y = 0;
};

}  // namespace packlab::gui
