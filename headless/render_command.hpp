// `packlab render slice|plot|panel|history`: images of packings and results, through the OSMesa
// backend (no display needed). Part of the rendering module: the packlab executable reaches it
// through render_module.hpp.
#pragma once
#include <string>
#include <vector>

#include "packlab/metric.hpp"
#include "packlab/render/chart.hpp"
#include "packlab/render/vector_figure.hpp"
#include "render_args.hpp"

namespace packlab::headless {

// Runs `render SUBCOMMAND` (render_subcommand()). UserError for bad input (before any file is
// written).
int render_command(const std::string& subcommand, const RenderArgs& args);

// The pieces, also used by the run report.
struct SliceRequest {
    std::string packing_path;
    double box = 0.0;
    std::string axis = "z";
    double at = 0.5, thickness = 3.0;
    std::string color_by = "species", style = "spheres", colormap = "viridis", title;
    int width = 1024, height = 1024;
    double dpi = 0.0;  // > 0: recorded in the PNG (pHYs)
    std::vector<std::string> plugin_files;  // --plugin files, loaded before discovery for --color-by
};
// Returns the number of drawn disks/spheres (periodic images included). UserError for bad options,
// an empty slab, an unreadable packing, a bad size or output path; nothing is written then.
std::size_t render_slice_png(const SliceRequest& request, const std::string& png_path);
// The same for a frame in memory (request.packing_path only names it in messages).
std::size_t render_slice_png(const Frame& frame, const SliceRequest& request, const std::string& png_path);

// The slice as SVG or PDF (render/slice_figure.hpp): vector circles, no GL context. Returns the
// number drawn, as render_slice_png; what the vector file shows differently from the PNG is
// appended to `warnings`. The file is written atomically (a failure leaves an existing one as it was).
std::size_t render_slice_vector(const Frame& frame, const SliceRequest& request, render::VectorFormat format,
                                const std::string& path, std::vector<std::string>& warnings);

// A chart of `curves` as a PNG.
void draw_chart_png(const std::vector<render::Curve>& curves, const render::ChartOptions& options, int width,
                    int height, const std::string& png_path);

}  // namespace packlab::headless
