// The 3D view's camera placements: the whole box fitted into the viewport (every corner inside,
// whatever its aspect), looking from the default angle or along an axis.
#pragma once

class vtkRenderer;

namespace packlab::gui {

// Places the camera looking along `direction` (need not be unit length) at the box [0, L]^3,
// `up` its view-up, then zooms so that the box's 8 corners fill at most `fill_x` and `fill_y` of
// the viewport's half-widths (view coordinates, 1 = the edge) around its centre.
void look_at_box(vtkRenderer* renderer, double L, const double direction[3], const double up[3], double fill_x,
                 double fill_y);

// Zooms the renderer's current camera (direction kept) until the box's corners fill at most
// `fill_x` and `fill_y` of the viewport's half-widths.
void fit_box(vtkRenderer* renderer, double L, double fill_x, double fill_y);

// The largest |view coordinate| of the box's corners, horizontally and vertically (1 = the edge).
void box_extent_in_view(vtkRenderer* renderer, double L, double& x, double& y);

}  // namespace packlab::gui
