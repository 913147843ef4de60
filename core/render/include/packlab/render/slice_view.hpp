// Slice view (Fig. 1 of the paper): the particles that cut or lie in a slab of the periodic box,
// seen along the slab normal. Pure VTK (no window system): the caller supplies the renderer and
// its window (OSMesa in headless/, Qt in gui/).
#pragma once
#include <cstddef>
#include <string>
#include <vector>

#include <vtkSmartPointer.h>

#include "packlab/metric.hpp"
#include "packlab/render/style.hpp"

class vtkActor;
class vtkRenderer;
class vtkRenderWindow;

namespace packlab::render {

struct SliceOptions {
    int axis = 2;              // slab normal: 0 x, 1 y, 2 z
    double at = 0.5;           // slab centre along the normal, fraction of the box edge, in [0, 1]
    double thickness = 3.0;    // slab thickness in particle diameters d_S = 2 r_S (> 0)
    enum class Style { spheres, disks } style = Style::spheres;
    // "species" (categorical palette, a legend naming each species present, one too) or the name of
    // the per-particle quantity in `values` (shown as the colour bar title).
    std::string color_by = "species";
    std::vector<double> values;  // one per particle, frame order; required unless color_by == "species"
    std::string colormap = "viridis";  // see colormap_names()
    bool color_bar = true;     // when colouring by values
    bool scale_bar = true;     // "n d_S = <SI length>" below the box face
    std::string title;         // drawn above the box face when not empty
};

// One drawn particle. In-plane axes: u = (axis + 1) % 3, v = (axis + 2) % 3 (u right, v up, the
// normal towards the viewer).
struct SlabParticle {
    std::size_t index;  // into the frame
    double u, v;        // in-plane centre, m, periodic image applied (may lie outside [0, L))
    double w;           // signed distance of the centre from the slab's mid-plane (minimum image), m
    double radius;      // drawn radius, m: the particle radius for spheres; for disks the radius of
                        // the projection of (sphere intersected with slab)
};

// Pure geometry (no VTK): a particle belongs when its sphere cuts or lies in the slab
// (|w| < thickness/2 + r, periodic along the normal; METHOD.md section 5). Each member also appears
// once per periodic in-plane image whose drawn disk reaches into the box face (centre within one
// drawn radius beyond an edge; corners give up to 4 entries). Order: by frame index, then
// image (-L, 0, +L in u, then in v). UserError for invalid options (axis, at, thickness, colour
// map, values of the wrong length).
std::vector<SlabParticle> particles_in_slab(const Frame& frame, const SliceOptions& options);
// particles_in_slab, and a UserError naming the slab when it holds no particle: what every drawn
// slice (add_slice, slice_figure) starts from.
std::vector<SlabParticle> particles_in_drawn_slab(const Frame& frame, const SliceOptions& options);

// The world rectangle (u_min, u_max, v_min, v_max, m) that a viewport of aspect width/height
// shows after add_slice: the box face [0, L]^2 centred, with margins for the title, scale bar and
// colour bar. Pixel (px, py) (py from the bottom) of a W x H viewport sees
// u = u_min + (px + 0.5) / W * (u_max - u_min), likewise v.
struct SliceRect {
    double u_min, u_max, v_min, v_max;
};
SliceRect slice_rect(const Frame& frame, const SliceOptions& options, double aspect);

// Adds the slice's actors (particles, box face outline, scale bar, colour bar or species legend,
// title) to the renderer, sets its background and a parallel-projection camera along the normal.
// The aspect ratio comes from the renderer's viewport in its render window when it has one (add the
// renderer to its window first), else 1. Returns the number of entries drawn (images included,
// as particles_in_slab). UserError when the slab holds no particle or the options are invalid.
std::size_t add_slice(vtkRenderer* renderer, const Frame& frame, const SliceOptions& options);

// The particle drawn on top at in-plane point (u, v) (m, as SlabParticle) of the slice add_slice
// draws with `options`: of the members whose drawn disk covers the point, the one whose drawn
// surface is nearest the viewer (spheres: w + sqrt(r^2 - d^2); disks: w). Returns the frame index,
// or -1 outside the box face (the mask covers the periodic images there) or over no particle.
long pick_in_slice(const Frame& frame, const SliceOptions& options, double u, double v);

// An outline (a ring 1.15 x the drawn radius, in `color`) around every drawn image of particle
// `index` in the slice add_slice draws with `options`, above the particles and below the mask; add
// it to that renderer. Null when the particle is not in the slab.
vtkSmartPointer<vtkActor> slice_outline(const Frame& frame, const SliceOptions& options, long index, const Rgb& color);

// Panels: one viewport per item, side by side in one row, each with its title.
struct PanelItem {
    Frame frame;
    SliceOptions options;
    std::string title;  // overrides options.title when not empty
};
// Creates one renderer per item, adds it to the window with viewport [k/n, (k+1)/n] x [0, 1]
// and fills it with add_slice. Returns the number drawn per item. UserError for no items.
std::vector<std::size_t> add_panel(vtkRenderWindow* window, const std::vector<PanelItem>& items);

// The scale bar for a view `span` metres wide: the largest {1, 2, 5} x 10^k structural diameters
// d_S = 2 `reference_radius` not above a quarter of the span, its length (m) and its text
// ("5 d_S = 2.5 um"). The slice's own bar and the GUI's zoomable one both use it.
struct ScaleBar {
    double diameters;
    double length;
    std::string text;
};
ScaleBar scale_bar_for(double reference_radius, double span);

// The SI text of a length in metres with a sensible unit: "2.5 um", "1.2 mm", "3 m" (3
// significant digits at most).
std::string format_length(double metres);

}  // namespace packlab::render
