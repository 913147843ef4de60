// `packlab render ...`: slices, panels and charts of packings and results, written as PNG through
// the OSMesa canvas. Every input is read and checked before the image is drawn; the PNG is written
// to a temporary name and renamed, so a failure leaves no file.
#include "render_command.hpp"

#include <fmt/format.h>
#include <vtkContextView.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <toml++/toml.h>
#include <filesystem>
#include <iostream>

#include "offscreen.hpp"
#include "packlab/analysis.hpp"
#include "packlab/error.hpp"
#include "packlab/plugin_loader.hpp"
#include "packlab/registry.hpp"
#include "packlab/packing.hpp"
#include "packlab/render/chart.hpp"
#include "packlab/render/image_file.hpp"
#include "packlab/render/particle_values.hpp"
#include "packlab/render/results_reader.hpp"
#include "packlab/render/slice_figure.hpp"
#include "packlab/render/slice_view.hpp"
#include "packlab/render/vector_figure.hpp"

namespace fs = std::filesystem;

namespace packlab::headless {

namespace {

int parse_axis(const std::string& axis) {
    if (axis == "x" || axis == "0") return 0;
    if (axis == "y" || axis == "1") return 1;
    if (axis == "z" || axis == "2") return 2;
    throw UserError(fmt::format("--axis {}: the slab normal must be x, y or z", axis));
}

// The output file: PNG, or also SVG and PDF where `vector` (render slice). One line naming the
// file and what is allowed, before anything is read or drawn.
void check_output_path(const std::string& path, bool vector) {
    const char* allowed = vector ? "*.png, *.svg or *.pdf" : "*.png";
    if (path.empty()) throw UserError(fmt::format("-o,--output FILE is required ({})", allowed));
    const std::string ext = lowercase_extension(path);
    if (ext != ".png" && !(vector && render::vector_format_of(path)))
        throw UserError(vector ? fmt::format("-o {}: the slice is written as PNG, SVG or PDF, from the file's extension; "
                                             "name it {}",
                                             path, allowed)
                               : fmt::format("-o {}: the image is written as PNG; name it *.png", path));
    std::error_code ec;
    if (fs::is_directory(path, ec)) throw UserError(fmt::format("-o {}: is a folder; give a file name {}", path, allowed));
    const fs::path parent = fs::path(path).parent_path();
    if (!parent.empty() && !fs::is_directory(parent, ec))
        throw UserError(fmt::format("-o {}: the folder {} does not exist", path, parent.string()));
}

void check_png_path(const std::string& path) { check_output_path(path, false); }

Frame read_frame(const std::string& path, double box) {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) throw UserError(fmt::format("{}: no such packing file", path));
    return frame_from_packing(read_packing(path, box));
}

// What --color-by METRIC[/SERIES[:COLUMN]] colours by: that metric, any loaded plugin's, computed
// on the frame with its defaults through the metric boundary; its Result says which per-particle
// series it has. Nothing to compute for species and radius.
std::vector<Result> color_by_results(const std::string& color_by, const std::vector<std::string>& plugin_files,
                                     const Frame& frame) {
    if (color_by == "species" || color_by == "radius") return {};
    const std::string metric = color_by.substr(0, color_by.find('/'));
    Registry registry;
    discover_plugins(plugin_files, registry);
    if (!registry.find(ComponentKind::metric, metric)) {
        std::vector<std::string> loaded;
        for (const ComponentInfo* c : registry.components())
            if (c->kind == ComponentKind::metric) loaded.push_back(c->name);
        throw UserError(fmt::format("--color-by {}: colour by species, radius, or a metric's per-particle series "
                                    "(METRIC, METRIC/SERIES or METRIC/SERIES:COLUMN); no metric '{}' is loaded "
                                    "(loaded: {})",
                                    color_by, metric, loaded.empty() ? std::string("none") : fmt::format("{}", fmt::join(loaded, ", "))));
    }
    return {compute_metric(registry, metric, default_metric_requests(registry, {metric}).front().params, frame)};
}

render::SliceOptions slice_options(const SliceRequest& r, const Frame& frame) {
    render::SliceOptions o;
    o.axis = parse_axis(r.axis);
    o.at = r.at;
    o.thickness = r.thickness;
    if (r.style == "spheres") o.style = render::SliceOptions::Style::spheres;
    else if (r.style == "disks") o.style = render::SliceOptions::Style::disks;
    else throw UserError(fmt::format("--style {}: the particles are drawn as spheres or disks", r.style));
    if (!(r.at >= 0.0 && r.at <= 1.0))
        throw UserError(fmt::format("--at {}: the slab centre is a fraction of the box edge, in [0, 1]", r.at));
    if (!(r.thickness > 0.0))
        throw UserError(fmt::format("--thickness {}: the slab thickness (in particle diameters) must be > 0", r.thickness));
    o.colormap = r.colormap;
    o.title = r.title;
    if (r.color_by == "species") {
        o.color_by = "species";
    } else {
        const std::vector<Result> results = color_by_results(r.color_by, r.plugin_files, frame);
        const std::string quantity = render::resolve_particle_quantity(r.color_by, frame, results);
        o.color_by = render::particle_quantity_label(quantity, frame, results);
        o.values = render::particle_values(frame, quantity, results);
    }
    return o;
}

// Default label of a run on a chart: the folder of its results.json ("out/quick" -> "quick").
std::string run_label(const std::string& results_path) {
    const fs::path p = fs::absolute(results_path).lexically_normal();
    const std::string folder = p.parent_path().filename().string();
    return folder.empty() ? p.stem().string() : folder;
}

const Result& find_metric(const std::vector<Result>& results, const std::string& metric, const std::string& file) {
    for (const auto& r : results)
        if (r.metric == metric) return r;
    std::vector<std::string> names;
    for (const auto& r : results) names.push_back(r.metric);
    throw UserError(fmt::format("{}: no metric '{}' (it has: {})", file, metric,
                                names.empty() ? std::string("none") : fmt::format("{}", fmt::join(names, ", "))));
}

// "METRIC/SERIES", or a bare SERIES name found in exactly one metric of `results`.
std::pair<std::string, std::string> split_series(const std::string& spec, const std::vector<Result>& results,
                                                 const std::string& file) {
    const auto slash = spec.find('/');
    if (slash != std::string::npos) {
        if (slash == 0 || slash + 1 == spec.size())
            throw UserError(fmt::format("--series {}: expected METRIC/SERIES, e.g. pore_size/exclusion_probability", spec));
        return {spec.substr(0, slash), spec.substr(slash + 1)};
    }
    std::vector<std::string> owners, all;
    for (const auto& r : results)
        for (const auto& s : r.series) {
            all.push_back(r.metric + "/" + s.name);
            if (s.name == spec) owners.push_back(r.metric);
        }
    if (owners.size() == 1) return {owners[0], spec};
    throw UserError(fmt::format("--series {}: {} in {}; give METRIC/SERIES, one of: {}", spec,
                                owners.empty() ? "no such series" : "ambiguous", file,
                                all.empty() ? std::string("(none)") : fmt::format("{}", fmt::join(all, ", "))));
}

// The slab and colouring options shared by `render slice` and `render panel`.
SliceRequest slab_request(const RenderArgs& a) {
    SliceRequest r;
    r.axis = a.axis;
    r.at = a.at;
    r.thickness = a.thickness;
    r.color_by = a.color_by;
    r.style = a.style;
    r.colormap = a.colormap;
    r.dpi = std::isnan(a.dpi) ? 0.0 : a.dpi;
    r.plugin_files = a.plugin_files;
    return r;
}

int render_slice(const RenderArgs& a) {
    SliceRequest r = slab_request(a);
    r.packing_path = a.packings.at(0);
    r.box = a.box;
    r.title = a.title;
    r.width = a.width != RenderArgs::unset ? a.width : 1024;
    // The box face is square: a width alone gives a square image.
    r.height = a.height != RenderArgs::unset ? a.height : r.width;
    check_image_size(r.width, r.height);
    check_output_path(a.output, true);
    const Frame frame = read_frame(r.packing_path, r.box);
    std::size_t n = 0;
    if (const auto format = render::vector_format_of(a.output)) {
        std::vector<std::string> warnings;
        n = render_slice_vector(frame, r, *format, a.output, warnings);
        for (const std::string& w : warnings) std::cerr << fmt::format("warning: {}: {}\n", a.output, w);
    } else {
        n = render_slice_png(frame, r, a.output);
    }
    std::cout << fmt::format("wrote {} ({}x{}, {} particles drawn)\n", a.output, r.width, r.height, n);
    return 0;
}

int render_panel(const RenderArgs& a) {
    const int n = static_cast<int>(a.packings.size());
    if (!a.titles.empty() && a.titles.size() != a.packings.size())
        throw UserError(fmt::format("--titles: {} given for {} packings (give one per packing, or none)",
                                    a.titles.size(), a.packings.size()));
    const int width = a.width != RenderArgs::unset ? a.width : std::min(max_image_edge, 800 * n);
    const int height = a.height != RenderArgs::unset ? a.height : 800;
    check_image_size(width, height);
    check_png_path(a.output);
    std::vector<render::PanelItem> items;
    for (int k = 0; k < n; ++k) {
        const SliceRequest r = slab_request(a);
        render::PanelItem item;
        item.frame = read_frame(a.packings[k], a.box);
        item.options = slice_options(r, item.frame);
        item.title = a.titles.empty() ? fs::path(a.packings[k]).filename().string() : a.titles[k];
        // An empty slab in any panel is an error naming that packing.
        if (render::particles_in_slab(item.frame, item.options).empty())
            throw UserError(fmt::format("{}: the slab (axis {}, at {}, {} diameters thick) holds no particle",
                                        a.packings[k], a.axis, a.at, a.thickness));
        items.push_back(std::move(item));
    }
    OffscreenCanvas canvas(width, height);
    const auto drawn = render::add_panel(canvas.window(), items);
    canvas.write_png(a.output, std::isnan(a.dpi) ? 0.0 : a.dpi);
    std::size_t total = 0;
    for (auto d : drawn) total += d;
    std::cout << fmt::format("wrote {} ({}x{}, {} panels, {} particles drawn)\n", a.output, width, height, n, total);
    return 0;
}

int render_plot(const RenderArgs& a) {
    const int width = a.width != RenderArgs::unset ? a.width : 800, height = a.height != RenderArgs::unset ? a.height : 600;
    check_image_size(width, height);
    check_png_path(a.output);
    std::vector<std::string> files = {a.results};
    files.insert(files.end(), a.with.begin(), a.with.end());
    if (!a.labels.empty() && a.labels.size() != files.size())
        throw UserError(fmt::format("--labels: {} given for {} results files (give one per file, or none)",
                                    a.labels.size(), files.size()));
    std::vector<render::Curve> curves;
    render::ChartOptions options;
    for (std::size_t k = 0; k < files.size(); ++k) {
        std::error_code ec;
        if (!fs::is_regular_file(files[k], ec)) throw UserError(fmt::format("{}: no such results file", files[k]));
        const std::vector<Result> results = render::read_results(files[k]);
        const auto [metric, series] = split_series(a.series, results, files[k]);
        const Result& result = find_metric(results, metric, files[k]);
        const std::string label = a.labels.empty() ? (files.size() > 1 ? run_label(files[k]) : std::string()) : a.labels[k];
        auto c = render::curves_for_series(result, series, label, static_cast<int>(k));
        if (k == 0) options = render::chart_options_for_series(result, series);
        curves.insert(curves.end(), c.begin(), c.end());
    }
    if (!a.title.empty()) options.title = a.title;
    if (a.log_x) options.log_x = true;
    if (a.log_y) options.log_y = true;
    draw_chart_png(curves, options, width, height, a.output);
    std::cout << fmt::format("wrote {} ({}x{}, {} curves)\n", a.output, width, height, curves.size());
    return 0;
}

int render_history(const RenderArgs& a) {
    const int width = a.width != RenderArgs::unset ? a.width : 800, height = a.height != RenderArgs::unset ? a.height : 600;
    check_image_size(width, height);
    check_png_path(a.output);
    std::string path = a.results;
    std::error_code ec;
    if (fs::is_directory(path, ec)) path = (fs::path(path) / "history.csv").string();
    if (!fs::is_regular_file(path, ec)) throw UserError(fmt::format("{}: no such VEM history file", path));
    const Result history = render::read_vem_history(path);
    const auto curves = render::curves_for_series(history, "history", a.labels.empty() ? "" : a.labels[0], 0);
    render::ChartOptions options = render::chart_options_for_series(history, "history");
    if (!a.title.empty()) options.title = a.title;
    draw_chart_png(curves, options, width, height, a.output);
    std::cout << fmt::format("wrote {} ({}x{}, {} rows)\n", a.output, width, height,
                             history.series.empty() ? 0 : history.series[0].rows.size());
    return 0;
}

}  // namespace

void draw_chart_png(const std::vector<render::Curve>& curves, const render::ChartOptions& options, int width,
                    int height, const std::string& png) {
    check_image_size(width, height);
    check_png_path(png);
    OffscreenCanvas canvas(width, height);
    auto view = vtkSmartPointer<vtkContextView>::New();  // destroyed before the canvas
    view->SetRenderWindow(canvas.window());
    render::add_chart(view, curves, options);
    canvas.write_png(png);
}

std::size_t render_slice_png(const SliceRequest& r, const std::string& png_path) {
    check_image_size(r.width, r.height);
    check_png_path(png_path);
    return render_slice_png(read_frame(r.packing_path, r.box), r, png_path);
}

std::size_t render_slice_png(const Frame& frame, const SliceRequest& r, const std::string& png_path) {
    check_image_size(r.width, r.height);
    check_png_path(png_path);
    const render::SliceOptions options = slice_options(r, frame);
    if (render::particles_in_slab(frame, options).empty())
        throw UserError(fmt::format("{}: the slab (axis {}, at {}, {} diameters thick) holds no particle",
                                    r.packing_path, r.axis, r.at, r.thickness));
    OffscreenCanvas canvas(r.width, r.height);
    auto renderer = vtkSmartPointer<vtkRenderer>::New();
    canvas.window()->AddRenderer(renderer);
    const std::size_t n = render::add_slice(renderer, frame, options);
    canvas.write_png(png_path, r.dpi);
    return n;
}

std::size_t render_slice_vector(const Frame& frame, const SliceRequest& r, render::VectorFormat format,
                                const std::string& path, std::vector<std::string>& warnings) {
    check_image_size(r.width, r.height);
    const render::SliceOptions options = slice_options(r, frame);
    if (render::particles_in_slab(frame, options).empty())
        throw UserError(fmt::format("{}: the slab (axis {}, at {}, {} diameters thick) holds no particle",
                                    r.packing_path, r.axis, r.at, r.thickness));
    render::SliceFigure slice = render::slice_figure(frame, options, r.width, r.height, r.dpi);
    warnings.insert(warnings.end(), slice.warnings.begin(), slice.warnings.end());
    write_file_atomically(path, render::vector_bytes(slice.figure, format, &warnings));
    return slice.drawn;
}

int render_command(const std::string& subcommand, const RenderArgs& args) {
    // The user's sizes, before anything is read or drawn. Below this many pixels a side VTK fails
    // inside the render (a 1x1 texture has no scalars) and prints its own error, and no chart or
    // slice is legible anyway; the largest size is the canvas's own limit.
    constexpr int min_image_edge = 16;
    for (const auto& [option, value] : {std::pair{"--width", args.width}, std::pair{"--height", args.height}})
        if (value != RenderArgs::unset && (value < min_image_edge || value > max_image_edge))
            throw UserError(fmt::format("{} {}: an image edge must be {} to {} pixels", option, value, min_image_edge,
                                        max_image_edge));
    if (!std::isnan(args.dpi)) render::check_dpi(args.dpi, "--dpi");
    if (subcommand == "slice") return render_slice(args);
    if (subcommand == "panel") return render_panel(args);
    if (subcommand == "plot") return render_plot(args);
    if (subcommand == "history") return render_history(args);
    throw UserError("render: give slice, panel, plot or history");
}

}  // namespace packlab::headless
