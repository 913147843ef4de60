// The run report (index.html + images) written at the end of `packlab run`.
#include "report.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <ostream>

#include "packlab/error.hpp"
#include "packlab/packing.hpp"
#include "packlab/render/chart.hpp"
#include "packlab/render/markup_text.hpp"
#include "packlab/render/slice_view.hpp"
#include "packlab/version.hpp"
#include "render_command.hpp"

namespace fs = std::filesystem;

namespace packlab::headless {

std::string html_escape(const std::string& text) { return render::markup_escape(text); }

std::string html_page_head(const std::string& title) {
    return fmt::format("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{}</title>\n",
                       html_escape(title)) +
           "<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}"
           "table{border-collapse:collapse;margin:0.5em 0 1.5em}th,td{border:1px solid #ccc;padding:3px 8px;"
           "text-align:left;vertical-align:top}td.num{text-align:right;font-family:monospace}"
           "figure{display:inline-block;margin:0.5em;vertical-align:top}img{max-width:100%;border:1px solid #ddd}"
           ".error{color:#b00}</style>\n</head>\n<body>\n";
}

std::string value_with_error(double value, double error) {
    if (!std::isfinite(value)) return "n/a";
    if (!(error > 0) || !std::isfinite(error)) return fmt::format("{:.6g}", value);
    const int digits = std::max(0, 1 - static_cast<int>(std::floor(std::log10(error))));
    if (digits <= 8 && std::fabs(value) < 1e6 && std::fabs(value) >= 1e-3)
        return fmt::format("{:.{}f} &plusmn; {:.{}f}", value, digits, error, digits);
    return fmt::format("{:.6g} &plusmn; {:.2g}", value, error);
}

namespace {

struct Figure {
    std::string file, caption, error;  // error: why it could not be drawn ("" = drawn)
};

// Provenance rows from OUT/run.json (protocol runs), as <tr>s.
std::string provenance_rows(const fs::path& run_json, std::uint64_t fallback_seed,
                            const std::vector<std::string>& fallback_plugins) {
    std::string rows = fmt::format("<tr><th>packlab</th><td>{}</td></tr>\n", html_escape(packlab::version()));
    std::error_code ec;
    if (!fs::is_regular_file(run_json, ec)) {
        rows += fmt::format("<tr><th>seed</th><td>{}</td></tr>\n", fallback_seed);
        std::string list;
        for (const auto& p : fallback_plugins) list += (list.empty() ? "" : "<br>") + html_escape(p);
        if (!list.empty()) rows += fmt::format("<tr><th>plugins</th><td>{}</td></tr>\n", list);
        return rows;
    }
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(read_text_file(run_json.string()));
    } catch (const std::exception& e) {
        throw UserError(fmt::format("{}: cannot be read for the report: {}", run_json.string(), e.what()));
    }
    if (j.contains("protocol") && j["protocol"].is_string())
        rows += fmt::format("<tr><th>protocol</th><td>{}</td></tr>\n", html_escape(j["protocol"].get<std::string>()));
    if (j.contains("seed") && j["seed"].is_number())
        rows += fmt::format("<tr><th>seed</th><td>{}</td></tr>\n", j["seed"].dump());
    else
        rows += fmt::format("<tr><th>seed</th><td>{}</td></tr>\n", fallback_seed);
    if (j.contains("plugins") && j["plugins"].is_array()) {
        std::string list;
        for (const auto& p : j["plugins"]) {
            const std::string id = p.value("id", std::string("?")), version = p.value("version", std::string("?"));
            list += fmt::format("{}{} {}", list.empty() ? "" : "<br>", html_escape(id), html_escape(version));
        }
        rows += fmt::format("<tr><th>plugins</th><td>{}</td></tr>\n", list);
    }
    if (j.contains("timings") && j["timings"].is_object() && j["timings"].contains("wall_s") &&
        j["timings"]["wall_s"].is_number())
        rows += fmt::format("<tr><th>protocol wall time</th><td>{:.1f} s</td></tr>\n",
                            j["timings"]["wall_s"].get<double>());
    if (j.contains("result") && j["result"].is_object()) {
        std::string list;
        for (const auto& [k, v] : j["result"].items())
            list += fmt::format("{}{} = {}", list.empty() ? "" : "<br>", html_escape(k), html_escape(v.dump()));
        rows += fmt::format("<tr><th>protocol result</th><td>{}</td></tr>\n", list);
    }
    return rows;
}

// Per metric, what results.json's provenance says computed it: "plugin ID VERSION (FILE, HASH);
// parameters: k = v, ..." as HTML, from OUT/results.json ("" for a metric it does not name).
std::map<std::string, std::string> metric_provenance(const fs::path& results_json) {
    std::map<std::string, std::string> out;
    std::error_code ec;
    if (!fs::is_regular_file(results_json, ec)) return out;
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(read_text_file(results_json.string()));
    } catch (const std::exception& e) {
        throw UserError(fmt::format("{}: cannot be read for the report: {}", results_json.string(), e.what()));
    }
    if (!j.contains("provenance") || !j["provenance"].is_object() || !j["provenance"].contains("metrics") ||
        !j["provenance"]["metrics"].is_object())
        return out;
    for (const auto& [name, m] : j["provenance"]["metrics"].items()) {
        if (!m.is_object()) continue;
        std::string params;
        if (m.contains("parameters") && m["parameters"].is_object())
            for (const auto& [k, v] : m["parameters"].items())
                params += fmt::format("{}{} = {}", params.empty() ? "" : ", ", html_escape(k), html_escape(v.dump()));
        out[name] = fmt::format("<p>computed by plugin <b>{} {}</b> ({}, {}); parameters: {}</p>\n",
                                html_escape(m.value("plugin", std::string("?"))),
                                html_escape(m.value("plugin_version", std::string("?"))),
                                html_escape(m.value("plugin_file", std::string("?"))),
                                html_escape(m.value("plugin_file_hash", std::string("?"))),
                                params.empty() ? std::string("none") : params);
    }
    return out;
}

}  // namespace

std::vector<std::string> write_run_report(const ReportInput& in, std::ostream& log) {
    const fs::path out(in.out_dir);
    std::vector<std::string> written;
    std::vector<Figure> figures;
    std::vector<std::string> failures;

    auto attempt = [&](Figure fig, auto&& draw) {
        try {
            draw((out / fig.file).string());
            written.push_back((out / fig.file).string());
        } catch (const std::exception& e) {
            fig.error = e.what();
            failures.push_back(fmt::format("{}: {}", fig.file, e.what()));
        }
        figures.push_back(std::move(fig));
    };

    // A protocol may make no packing (a test or a pure analysis protocol): then there is no slice.
    const bool has_packing = in.packing != nullptr && !in.packing->particles.empty();
    if (has_packing) {
        const Frame frame = frame_from_packing(*in.packing);
        // The slab at z = L/2, unless a sparse packing leaves it empty (a cluster, a few particles
        // in a big box): then it is centred on the median particle, so the report still shows one.
        SliceRequest r;
        r.packing_path = in.scene_name.empty() ? "packing" : in.scene_name;
        r.width = r.height = in.slice_size;
        r.title = in.scene_name.empty() ? std::string() : in.scene_name;
        std::string where = "at z = L/2";
        render::SliceOptions probe;
        probe.axis = 2;
        probe.at = r.at;
        probe.thickness = r.thickness;
        if (render::particles_in_slab(frame, probe).empty()) {
            std::vector<double> z = frame.z;
            std::nth_element(z.begin(), z.begin() + static_cast<std::ptrdiff_t>(z.size() / 2), z.end());
            r.at = z[z.size() / 2] / frame.box_edge;
            where = fmt::format("at z = {:.3f} L, the median particle's height (the slab at L/2 holds no particle)", r.at);
        }
        attempt({"slice.png", fmt::format("Slice through the final packing: a slab 3 particle diameters thick {}, "
                                          "seen along z (particles that cut or lie in the slab).", where), ""},
                [&](const std::string& png) { render_slice_png(frame, r, png); });
    }
    for (const auto& result : in.results) {
        const std::string series = render::headline_series(result);
        if (series.empty()) continue;
        attempt({fmt::format("{}_{}.png", result.metric, series), fmt::format("{}: {}", result.metric, series), ""},
                [&](const std::string& png) {
                    const auto curves = render::curves_for_series(result, series, in.scene_name, 0);
                    const auto options = render::chart_options_for_series(result, series);
                    draw_chart_png(curves, options, in.chart_width, in.chart_height, png);
                });
    }
    std::error_code ec;
    if (fs::is_regular_file(out / "history.csv", ec)) {
        attempt({"vem_history.png", "VEM history: coordination number and overlap against cycle.", ""},
                [&](const std::string& png) {
                    const Result history = render::read_vem_history((out / "history.csv").string());
                    const auto curves = render::curves_for_series(history, "history", "", 0);
                    const auto options = render::chart_options_for_series(history, "history");
                    draw_chart_png(curves, options, in.chart_width, in.chart_height, png);
                });
    }

    // ---- index.html ----
    std::string h;
    const std::string title = in.scene_name.empty() ? std::string("packlab run") : "packlab run: " + in.scene_name;
    h += html_page_head(title);
    h += fmt::format("<h1>{}</h1>\n", html_escape(title));
    h += "<h2>Scene</h2>\n<table>\n";
    h += fmt::format("<tr><th>name</th><td>{}</td></tr>\n", html_escape(in.scene_name));
    h += fmt::format("<tr><th>file</th><td>{}</td></tr>\n", html_escape(in.scene_path));
    if (has_packing)
        h += fmt::format("<tr><th>packing</th><td>{} particles, box edge {:.6g} (file units)</td></tr>\n",
                         in.packing->particles.size(), in.packing->box_edge);
    else
        h += "<tr><th>packing</th><td>the run made no packing</td></tr>\n";
    h += "</table>\n";

    if (!failures.empty()) {
        h += "<p class=\"error\">Some images could not be drawn:</p>\n<ul class=\"error\">\n";
        for (const auto& f : failures) h += fmt::format("<li>{}</li>\n", html_escape(f));
        h += "</ul>\n";
    }

    h += "<h2>Images</h2>\n";
    for (const auto& f : figures) {
        if (!f.error.empty()) continue;
        h += fmt::format("<figure><a href=\"{0}\"><img src=\"{0}\" alt=\"{1}\"></a><figcaption>{1}</figcaption></figure>\n",
                         html_escape(f.file), html_escape(f.caption));
    }

    h += "<h2>Results</h2>\n";
    if (in.results.empty()) h += "<p>The scene computes no metrics.</p>\n";
    const auto provenance = metric_provenance(out / "results.json");
    for (const auto& r : in.results) {
        h += fmt::format("<h3>{}</h3>\n<table>\n<tr><th>quantity</th><th>value &plusmn; standard error</th><th>unit</th>"
                         "<th>meaning</th></tr>\n", html_escape(r.metric));
        for (const auto& s : r.scalars)
            h += fmt::format("<tr><td>{}</td><td class=\"num\">{}</td><td>{}</td><td>{}</td></tr>\n", html_escape(s.name),
                             value_with_error(s.value, s.error), html_escape(s.unit == "1" ? "" : s.unit),
                             html_escape(s.doc));
        h += "</table>\n";
        for (const auto& fit : r.fits) {
            std::string params;
            for (std::size_t k = 0; k < fit.parameter_names.size() && k < fit.parameters.size(); ++k)
                params += fmt::format("{}{} = {}", params.empty() ? "" : ", ", html_escape(fit.parameter_names[k]),
                                      value_with_error(fit.parameters[k], k < fit.errors.size() ? fit.errors[k] : 0.0));
            h += fmt::format("<p>fit <b>{}</b> of {}: <code>{}</code>: {} (R&sup2; = {:.4f})</p>\n", html_escape(fit.name),
                             html_escape(fit.series), html_escape(fit.model), params, fit.r2);
        }
        for (const auto& w : r.warnings) h += fmt::format("<p class=\"error\">warning: {}</p>\n", html_escape(w));
        if (const auto found = provenance.find(r.metric); found != provenance.end()) h += found->second;
    }

    h += "<h2>Provenance</h2>\n<table>\n";
    h += provenance_rows(out / "run.json", in.seed, in.plugins);
    h += "</table>\n<h2>Files</h2>\n<ul>\n";
    std::vector<std::string> files;
    for (fs::directory_iterator it(out, ec), end; !ec && it != end; it.increment(ec))
        if (it->is_regular_file(ec) && it->path().filename() != "index.html") files.push_back(it->path().filename().string());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) h += fmt::format("<li><a href=\"{0}\">{0}</a></li>\n", html_escape(f));
    h += "</ul>\n</body>\n</html>\n";
    const std::string index = (out / "index.html").string();
    write_file_atomically(index, h);
    written.push_back(index);

    for (const auto& w : written) log << "report: wrote " << w << "\n";
    if (!failures.empty())
        throw std::runtime_error(fmt::format("the run report is incomplete ({} image{} failed): {}", failures.size(),
                                             failures.size() == 1 ? "" : "s", fmt::join(failures, "; ")));
    return written;
}

}  // namespace packlab::headless
