// The slice (slice_view.hpp) as vector shapes for SVG and PDF: one circle per entry of
// particles_in_slab (periodic images included) at the same place, size and colour as add_slice
// draws it, clipped to the box face, with the box outline, title, scale bar and colour bar or
// species legend. No VTK rendering: it works without any GL context.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "packlab/metric.hpp"
#include "packlab/render/slice_view.hpp"
#include "packlab/render/vector_figure.hpp"

namespace packlab::render {

struct SliceFigure {
    Figure figure;
    std::size_t drawn = 0;              // particle circles, as add_slice's count
    std::vector<std::string> warnings;  // what the vector file shows differently from the PNG
};

// The slice of `frame` on a width x height pixel page (dpi as Figure::dpi). `view`: the world
// rectangle shown (the GUI's pan and zoom); default slice_rect(frame, options, width / height),
// as add_slice frames it. Pixel x = (u - u_min) / (u_max - u_min) * width, likewise y from v,
// from the bottom. Particles are painted farthest first (spheres by their nearest point w + r,
// disks by w), standing in for the PNG's depth buffer. UserError as add_slice (bad options, an
// empty slab).
SliceFigure slice_figure(const Frame& frame, const SliceOptions& options, int width, int height, double dpi,
                         const std::optional<SliceRect>& view = std::nullopt);

}  // namespace packlab::render
