// `packlab render ...`: its subcommands and options (CLI11 only). The drawing is in the rendering
// module (render_command.cpp), loaded once the command line has been parsed.
#include "render_args.hpp"

#include <CLI/CLI.hpp>

namespace packlab::headless {

namespace {

void add_size_options(CLI::App* sub, RenderArgs& args, const std::string& defaults, bool vector = false) {
    sub->add_option("--width", args.width, "image width in pixels (default " + defaults + ")");
    sub->add_option("--height", args.height, "image height in pixels");
    sub->add_option("-o,--output", args.output,
                    vector ? "the file to write: *.png, or *.svg / *.pdf (vector circles; the page is WIDTH / DPI "
                             "inches, 96 pixels per inch without --dpi)"
                           : "the PNG file to write")
        ->required();
    sub->add_option("--title", args.title, "title drawn above the image content");
}

void add_slab_options(CLI::App* sub, RenderArgs& args) {
    sub->add_option("--box", args.box, "box edge, in the file's length unit, for plain x y z r files");
    sub->add_option("--axis", args.axis, "slab normal: x, y or z (default z)");
    sub->add_option("--at", args.at, "slab centre along the normal, fraction of the box edge in [0, 1] (default 0.5)");
    sub->add_option("--thickness", args.thickness, "slab thickness in particle diameters d_S (default 3)");
    sub->add_option("--color-by", args.color_by,
                    "species (default), radius, or a metric's per-particle series: METRIC (e.g. coordination: contact "
                    "numbers), METRIC/SERIES or METRIC/SERIES:COLUMN (e.g. voronoi/volumes:nu), the metric computed "
                    "with its defaults");
    sub->add_option("--style", args.style, "spheres (shaded, default) or disks (cross-sections in the slab)");
    sub->add_option("--colormap", args.colormap, "colour map for a per-particle value: viridis, plasma, coolwarm, gray");
    sub->add_option("--dpi", args.dpi,
                    "print resolution recorded in the PNG (e.g. 300: --width 2126 is 180 mm wide in print); the page size of an SVG or PDF");
}

}  // namespace

CLI::App* add_render_command(CLI::App& app, RenderArgs& args) {
    CLI::App* render = app.add_subcommand("render", "draw a slice, panel or chart as a PNG, a slice also as SVG or PDF (no display needed)");
    render->fallthrough();
    render->require_subcommand(1);

    CLI::App* slice = render->add_subcommand("slice", "a slab of a packing seen along its normal (Fig. 1 of the paper)");
    slice->fallthrough();
    slice->add_option("packing", args.packings, "packing file (native, LAMMPS data, extended XYZ, x y z r with --box)")
        ->required()
        ->expected(1);
    add_slab_options(slice, args);
    add_size_options(slice, args, "1024 x 1024", true);

    CLI::App* panel = render->add_subcommand("panel", "slices of several packings side by side, with titles");
    panel->fallthrough();
    panel->add_option("packings", args.packings, "packing files, one panel each")->required();
    panel->add_option("--titles", args.titles, "one title per packing (default: the file names)");
    add_slab_options(panel, args);
    add_size_options(panel, args, "800 per panel x 800");

    CLI::App* plot = render->add_subcommand("plot", "a chart of one result series, with its fits; several runs on one chart");
    plot->fallthrough();
    plot->add_option("results", args.results, "results.json of a run or of packlab analyze")->required();
    plot->add_option("--series", args.series,
                     "METRIC/SERIES, e.g. pore_size/exclusion_probability, density_fluctuation/fluctuations, "
                     "voronoi/histogram")
        ->required();
    plot->add_option("--with", args.with, "another results.json drawn on the same chart (repeatable)");
    plot->add_option("--labels", args.labels, "legend label per results file (default: their folder names)");
    plot->add_flag("--log-x", args.log_x, "logarithmic x axis");
    plot->add_flag("--log-y", args.log_y, "logarithmic y axis");
    add_size_options(plot, args, "800 x 600");

    CLI::App* history = render->add_subcommand("history", "the VEM history: CN and overlap against cycle");
    history->fallthrough();
    history->add_option("history", args.results, "DIR/history.csv of a vem run (or DIR)")->required();
    history->add_option("--labels", args.labels, "legend label");
    add_size_options(history, args, "800 x 600");
    return render;
}

std::string render_subcommand(const CLI::App& render) {
    for (const char* name : {"slice", "panel", "plot", "history"})
        if (render.got_subcommand(name)) return name;
    return "";
}

}  // namespace packlab::headless
