#include "view3d_camera.hpp"

#include <vtkCamera.h>
#include <vtkRenderer.h>

#include <algorithm>
#include <cmath>

namespace packlab::gui {

void box_extent_in_view(vtkRenderer* renderer, double L, double& x, double& y) {
    x = y = 0.0;
    for (int k = 0; k < 8; ++k) {
        renderer->SetWorldPoint(k & 1 ? L : 0.0, k & 2 ? L : 0.0, k & 4 ? L : 0.0, 1.0);
        renderer->WorldToView();
        double view[3];
        renderer->GetViewPoint(view);
        x = std::max(x, std::abs(view[0]));
        y = std::max(y, std::abs(view[1]));
    }
}

void fit_box(vtkRenderer* renderer, double L, double fill_x, double fill_y) {
    vtkCamera* cam = renderer->GetActiveCamera();
    // ResetCamera fits the box's bounding sphere; the corners then fill less than the view, and
    // a zoom brings them to the wanted fill. Perspective makes the zoom slightly nonlinear:
    // a few rounds converge.
    renderer->ResetCamera(0.0, L, 0.0, L, 0.0, L);
    for (int round = 0; round < 4; ++round) {
        double x = 0, y = 0;
        box_extent_in_view(renderer, L, x, y);
        if (!(x > 0.0) || !(y > 0.0)) return;
        const double zoom = std::min(fill_x / x, fill_y / y);
        if (std::abs(zoom - 1.0) < 1e-3) break;
        cam->Zoom(zoom);
        renderer->ResetCameraClippingRange(0.0, L, 0.0, L, 0.0, L);
    }
}

void look_at_box(vtkRenderer* renderer, double L, const double direction[3], const double up[3], double fill_x,
                 double fill_y) {
    vtkCamera* cam = renderer->GetActiveCamera();
    const double c = 0.5 * L;
    const double norm = std::sqrt(direction[0] * direction[0] + direction[1] * direction[1] + direction[2] * direction[2]);
    cam->SetFocalPoint(c, c, c);
    cam->SetPosition(c - 3.0 * L * direction[0] / norm, c - 3.0 * L * direction[1] / norm, c - 3.0 * L * direction[2] / norm);
    cam->SetViewUp(up[0], up[1], up[2]);
    cam->OrthogonalizeViewUp();
    fit_box(renderer, L, fill_x, fill_y);
}

}  // namespace packlab::gui
