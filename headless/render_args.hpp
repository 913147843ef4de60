// `packlab render slice|plot|panel|history`: the command line only (CLI11, no VTK). The packlab
// executable parses it; the drawing is done by the rendering module (render_module.hpp), which is
// loaded only when something is drawn.
#pragma once
#include <limits>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace packlab::headless {

struct RenderArgs {
    // shared
    std::string output;
    static constexpr int unset = std::numeric_limits<int>::min();
    int width = unset, height = unset;  // unset = the subcommand's default
    // slice, panel: the print resolution recorded in the PNG; NaN: not given, nothing recorded.
    double dpi = std::numeric_limits<double>::quiet_NaN();
    std::string title;
    // slice, panel
    std::vector<std::string> packings;
    std::vector<std::string> titles;
    double box = 0.0;
    std::string axis = "z";
    double at = 0.5;
    double thickness = 3.0;
    std::string color_by = "species";
    std::string style = "spheres";
    std::string colormap = "viridis";
    // plot, history
    std::string results;
    std::string series;
    std::vector<std::string> with;
    std::vector<std::string> labels;
    bool log_x = false, log_y = false;
    // packlab's --plugin files: `--color-by METRIC` computes a metric of any plugin a run could load.
    std::vector<std::string> plugin_files;
};

// Adds `render` and its subcommands to `app`; returns the `render` subcommand.
CLI::App* add_render_command(CLI::App& app, RenderArgs& args);

// The subcommand chosen on `render` ("slice", "panel", "plot" or "history"; "" if none).
std::string render_subcommand(const CLI::App& render);

}  // namespace packlab::headless
