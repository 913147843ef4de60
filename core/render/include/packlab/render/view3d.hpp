// 3D view of a whole periodic packing: imposter spheres and the box outline.
#pragma once
#include <cstddef>
#include <string>
#include <vector>

#include <vtkSmartPointer.h>

#include "packlab/metric.hpp"

class vtkActor;
class vtkRenderer;

namespace packlab::render {

struct View3DOptions {
    std::string color_by = "species";  // as SliceOptions
    std::vector<double> values;        // per particle when color_by != "species"
    std::string colormap = "viridis";
    bool color_bar = true;
    double azimuth = 30.0, elevation = 20.0;  // camera angles, degrees, from the +z... view of the box
    bool parallel = false;                    // parallel projection instead of perspective
    std::string title;
};

// Adds the spheres (wrapped centres, radius from the frame), the box outline and an overlay
// (title, colour bar or species legend); sets background and camera. Returns the number of
// spheres. UserError for an empty frame or invalid options.
// The spheres are the renderer's first actor (view3d_spheres).
std::size_t add_view3d(vtkRenderer* renderer, const Frame& frame, const View3DOptions& options = {});

// The spheres' actor add_view3d added to `renderer` (its first actor), or null.
vtkActor* view3d_spheres(vtkRenderer* renderer);

// A stand-in for add_view3d's spheres while the camera moves (level of detail): every k-th
// particle, k = ceil(n / max_spheres), at its own radius and in the colour add_view3d gives it.
// Not added to any renderer. Null when the frame has at most max_spheres particles.
vtkSmartPointer<vtkActor> view3d_coarse_spheres(const Frame& frame, const View3DOptions& options, std::size_t max_spheres);

}  // namespace packlab::render

namespace packlab::render {

// The particle a ray hits first, as drawn by add_view3d (wrapped centres, no periodic images):
// the smallest t >= 0 with |origin + t direction - centre| = radius. `direction` need not be unit
// length. Returns the frame index, or -1 when the ray misses every sphere. Pure geometry.
long pick_particle(const Frame& frame, const double origin[3], const double direction[3]);

}  // namespace packlab::render
