// DIR/index.html of a study: provenance, tables, fits, figures, runs.
#include "study_report.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <optional>

#include "packlab/packing.hpp"
#include "packlab/render/csv_text.hpp"
#include "packlab/run_folder.hpp"
#include "packlab/version.hpp"
#include "report.hpp"

namespace fs = std::filesystem;

namespace packlab::headless {

namespace {

using json = nlohmann::ordered_json;

std::string link(const std::string& href, const std::string& text) {
    return fmt::format("<a href=\"{}\">{}</a>", html_escape(href), html_escape(text));
}

std::string utc_now() {
    const std::time_t t = std::time(nullptr);
    std::tm tm{};
    gmtime_r(&t, &tm);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S UTC", &tm);
    return buf;
}

// A CSV field that is a number, shown to 6 significant digits (the CSV beside keeps every digit).
std::optional<double> number_of(const std::string& s) {
    if (s.empty()) return std::nullopt;
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (end != s.c_str() + s.size()) return std::nullopt;
    return v;
}

// A [[table]]'s CSV, whatever its columns, as an HTML table.
std::string table_html(const fs::path& csv) {
    const render::CsvText t = render::read_csv_text(csv.string(), "cannot be read", "is empty (no header)");
    std::string h = "<table>\n<tr>";
    for (const auto& c : t.header) h += "<th>" + html_escape(c) + "</th>";
    h += "</tr>\n";
    for (const auto& row : t.rows) {
        h += "<tr>";
        for (const auto& f : row.fields) {
            const auto v = number_of(f);
            h += v ? fmt::format("<td class=\"num\">{:.6g}</td>", *v) : "<td>" + html_escape(f) + "</td>";
        }
        h += "</tr>\n";
    }
    return h + "</table>\n";
}

// One fit entry as table cells by column: every number with a NAME_error beside it as
// "value &plusmn; error" (the error unknown when null), every other member as it is; nested
// objects are rows of their own (add_rows). Each cell: its column, its HTML, whether a number.
struct Cell {
    std::string key, html;
    bool number = false;
};
using Row = std::vector<Cell>;

Row entry_cells(const json& e) {
    Row r;
    for (const auto& [key, v] : e.items()) {
        if (v.is_object() || v.is_array()) continue;
        if (key.size() > 6 && key.compare(key.size() - 6, 6, "_error") == 0 && e.contains(key.substr(0, key.size() - 6)))
            continue;
        if (key == "covariance") continue;  // in study.json; no reader of the page needs it
        std::string cell;
        if (v.is_number() && e.contains(key + "_error")) {
            const json& err = e[key + "_error"];
            cell = err.is_number() ? value_with_error(v.get<double>(), err.get<double>())
                                   : value_with_error(v.get<double>(), 0) + " (error unknown)";
        } else if (v.is_number_float()) {
            cell = fmt::format("{:.6g}", v.get<double>());
        } else if (v.is_string()) {
            cell = html_escape(v.get<std::string>());
        } else {
            cell = html_escape(v.dump());
        }
        r.push_back({key, cell, v.is_number()});
    }
    return r;
}

void add_rows(const json& entry, const std::string& part, std::vector<std::pair<std::string, Row>>& rows) {
    Row cells = entry_cells(entry);
    bool nested = false;
    for (const auto& [key, v] : entry.items())
        if (v.is_object()) nested = true;
    if (!nested || cells.size() > 0) rows.emplace_back(part, cells);
    for (const auto& [key, v] : entry.items())
        if (v.is_object()) add_rows(v, part.empty() ? key : part + "." + key, rows);
}

std::string fit_html(const std::string& name, const json& fit, const Study& study) {
    std::string h = fmt::format("<h3 id=\"fit-{0}\">{0}</h3>\n", html_escape(name));
    for (const auto& spec : study.fits)
        if (spec.name == name)
            h += fmt::format("<p>model <code>{}</code>: {}{} against {}{}</p>\n", html_escape(spec.model),
                             spec.inverse_y || spec.model == "inverse_k_law" ? "1/" : "", html_escape(spec.y),
                             html_escape(spec.x), spec.by.empty() ? "" : ", by " + html_escape(spec.by));
    std::vector<std::pair<std::string, Row>> rows;
    if (fit.is_array())
        for (const auto& e : fit) add_rows(e, "", rows);
    else
        add_rows(fit, "", rows);
    std::vector<std::string> columns;
    bool parts = false;
    for (const auto& [part, cells] : rows) {
        parts = parts || !part.empty();
        for (const auto& cell : cells)
            if (std::find(columns.begin(), columns.end(), cell.key) == columns.end()) columns.push_back(cell.key);
    }
    h += "<table>\n<tr>";
    if (parts) h += "<th></th>";
    for (const auto& c : columns) h += "<th>" + html_escape(c == "r2" ? "R^2" : c) + "</th>";
    h += "</tr>\n";
    for (const auto& [part, cells] : rows) {
        const bool failed = std::any_of(cells.begin(), cells.end(), [](const Cell& c) { return c.key == "error"; });
        h += failed ? "<tr class=\"error\">" : "<tr>";
        if (parts) h += "<th>" + html_escape(part) + "</th>";
        for (const auto& c : columns) {
            const auto it = std::find_if(cells.begin(), cells.end(), [&](const Cell& cell) { return cell.key == c; });
            h += fmt::format("<td{}>{}</td>", it != cells.end() && it->number ? " class=\"num\"" : "",
                             it == cells.end() ? "" : it->html);
        }
        h += "</tr>\n";
    }
    return h + "</table>\n";
}

}  // namespace

std::string write_study_report(const StudyReportInput& in) {
    const Study& study = *in.study;
    const fs::path dir(in.dir);
    std::error_code ec;
    const auto runs = study.runs();
    std::size_t finished = 0;
    std::vector<std::string> states;
    for (const auto& r : runs) {
        const auto c = inspect_folder((dir / r.folder).string());
        std::string state = c.state.empty() ? (fs::exists(dir / r.folder, ec) ? "not started" : "not run yet") : c.state;
        if (c.stale) state = "killed (stale: " + state + ")";
        finished += state == "finished";
        states.push_back(state);
    }

    std::string h = html_page_head("packlab study: " + study.name);
    h += fmt::format("<h1>packlab study: {}</h1>\n", html_escape(study.name));
    h += "<h2>Provenance</h2>\n<table>\n";
    h += fmt::format("<tr><th>packlab</th><td>{}</td></tr>\n", html_escape(packlab::version()));
    h += fmt::format("<tr><th>study file</th><td>{} (the copy recorded in this folder)</td></tr>\n",
                     link("study.toml", "study.toml"));
    h += fmt::format("<tr><th>base scene</th><td>{}</td></tr>\n", link("base_scene.toml", "base_scene.toml"));
    if (!study.reference.path.empty())
        h += fmt::format("<tr><th>published values</th><td>{}: {}</td></tr>\n", link("reference.toml", "reference.toml"),
                         html_escape(study.reference.source));
    h += fmt::format("<tr><th>seeds</th><td>{}</td></tr>\n", fmt::join(study.seeds, ", "));
    h += fmt::format("<tr><th>runs</th><td>{} points x {} seeds = {} runs, {} finished</td></tr>\n", study.points.size(),
                     study.seeds.size(), runs.size(), finished);
    h += fmt::format("<tr><th>swept</th><td>{}</td></tr>\n", html_escape(fmt::format("{}", fmt::join(study.keys, ", "))));
    h += fmt::format("<tr><th>date</th><td>{}</td></tr>\n", utc_now());
    h += fmt::format("<tr><th>command</th><td><code>{}</code></td></tr>\n", html_escape(in.command));
    h += fmt::format("<tr><th>aggregates</th><td>{}</td></tr>\n", link("study.json", "study.json"));
    h += "</table>\n";

    h += "<h2>Figures</h2>\n";
    if (in.figures.empty()) h += "<p>The study file declares no [[figure]].</p>\n";
    for (const auto& f : in.figures) {
        if (!f.error.empty()) {
            h += fmt::format("<p class=\"error\" id=\"figure-{0}\">figure {0} not drawn: {1}</p>\n", html_escape(f.name),
                             html_escape(f.error));
            continue;
        }
        h += fmt::format("<figure id=\"figure-{0}\"><a href=\"{1}\"><img src=\"{1}\" alt=\"{0}\"></a><figcaption><b>{0}</b>: "
                         "{2}",
                         html_escape(f.name), html_escape(f.file), html_escape(f.caption));
        for (const auto& n : f.notes) h += fmt::format("<br><span class=\"error\">{}</span>", html_escape(n));
        h += "</figcaption></figure>\n";
    }

    h += "<h2>Tables</h2>\n";
    if (study.tables.empty()) h += "<p>The study file declares no [[table]].</p>\n";
    for (const auto& t : study.tables) {
        const std::string file = t.name + ".csv";
        h += fmt::format("<h3 id=\"table-{}\">{}</h3>\n", html_escape(t.name), link(file, file));
        try {
            h += table_html(dir / file);
        } catch (const std::exception& e) {
            h += fmt::format("<p class=\"error\">{}</p>\n", html_escape(e.what()));
        }
    }

    h += "<h2>Fits</h2>\n";
    const json fits = json::parse(in.fits_json, nullptr, false);
    if (!fits.is_object() || fits.empty()) h += "<p>The study file declares no [[fit]].</p>\n";
    else
        for (const auto& [name, fit] : fits.items()) h += fit_html(name, fit, study);

    h += "<h2>Runs</h2>\n<table>\n<tr><th>run</th><th>seed</th><th>state</th><th>report</th><th>log</th></tr>\n";
    for (std::size_t k = 0; k < runs.size(); ++k) {
        const auto& r = runs[k];
        const std::string name = fs::path(r.folder).filename().string();
        const bool done = states[k] == "finished";
        const std::string report = fs::is_regular_file(dir / r.folder / "index.html", ec)
                                       ? link(r.folder + "/index.html", "index.html") : "";
        const std::string log_file = "logs/" + name + ".log";
        h += fmt::format("<tr{}><td>{}</td><td class=\"num\">{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
                         done ? "" : " class=\"error\"",
                         fs::exists(dir / r.folder, ec) ? link(r.folder + "/", name) : html_escape(name), r.seed,
                         html_escape(states[k]), report,
                         fs::is_regular_file(dir / log_file, ec) ? link(log_file, "log") : "");
    }
    h += "</table>\n</body>\n</html>\n";
    const std::string index = (dir / "index.html").string();
    write_file_atomically(index, h);
    return index;
}

}  // namespace packlab::headless
