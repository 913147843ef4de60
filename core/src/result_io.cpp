// results.json and series CSVs.
#include "packlab/result_io.hpp"

#include <filesystem>
#include <fmt/format.h>

#include "packlab/json.hpp"
#include "packlab/packing.hpp"

namespace packlab {

namespace {

// A series' plot hints as results.json's "plot" object: only what is set, so a file stays short
// and a reader's defaults are the writer's.
std::string plot_json(const PlotHints& h) {
    std::vector<std::string> fields;
    const auto text = [&](const char* key, const std::string& v) {
        if (!v.empty()) fields.push_back(fmt::format("{}: {}", json_string(key), json_string(v)));
    };
    const auto flag = [&](const char* key, bool v) {
        if (v) fields.push_back(fmt::format("{}: true", json_string(key)));
    };
    text("x", h.x);
    if (!h.y.empty()) {
        std::vector<std::string> lines;
        for (const auto& l : h.y) {
            std::string line = fmt::format("{{\"column\": {}, \"style\": {}", json_string(l.column),
                                           json_string(l.points && l.line ? "points+lines" : l.line ? "lines" : "points"));
            if (!l.label.empty()) line += fmt::format(", \"label\": {}", json_string(l.label));
            if (l.right_axis) line += ", \"axis\": \"right\"";
            if (!l.error.empty()) line += fmt::format(", \"error\": {}", json_string(l.error));
            lines.push_back(line + "}");
        }
        fields.push_back(fmt::format("\"y\": [{}]", fmt::join(lines, ", ")));
    }
    flag("log_x", h.log_x);
    flag("log_y", h.log_y);
    text("title", h.title);
    text("x_label", h.x_label);
    text("y_label", h.y_label);
    text("y2_label", h.y2_label);
    flag("headline", h.headline);
    return fmt::format("{{{}}}", fmt::join(fields, ", "));
}

}  // namespace

std::string results_json(const std::vector<Result>& results, const std::string& provenance_json) {
    std::string out = "{\n";
    bool first_metric = true;
    if (!provenance_json.empty()) {
        out += "  \"provenance\": " + provenance_json;
        first_metric = false;
    }
    for (const auto& r : results) {
        out += first_metric ? "" : ",\n";
        first_metric = false;
        out += fmt::format("  {}: {{\n", json_string(r.metric));
        for (const auto& s : r.scalars)
            out += fmt::format("    {}: {{\"value\": {}, \"error\": {}, \"unit\": {}}},\n", json_string(s.name),
                               json_number(s.value), json_number(s.error), json_string(s.unit));
        out += "    \"fits\": {";
        for (std::size_t k = 0; k < r.fits.size(); ++k) {
            const auto& f = r.fits[k];
            out += fmt::format("{}\n      {}: {{\"model\": {}, \"series\": {}, ", k ? "," : "", json_string(f.name),
                               json_string(f.model), json_string(f.series));
            if (!f.x_column.empty() || !f.y_column.empty())
                out += fmt::format("\"x\": {}, \"y\": {}, ", json_string(f.x_column), json_string(f.y_column));
            out += fmt::format("\"r2\": {}, \"parameters\": {{", json_number(f.r2));
            for (std::size_t p = 0; p < f.parameter_names.size(); ++p)
                out += fmt::format("{}{}: {{\"value\": {}, \"error\": {}}}", p ? ", " : "", json_string(f.parameter_names[p]),
                                   json_number(f.parameters[p]), json_number(p < f.errors.size() ? f.errors[p] : 0.0));
            out += "}}";
        }
        out += r.fits.empty() ? "},\n" : "\n    },\n";
        out += "    \"series\": {";
        for (std::size_t k = 0; k < r.series.size(); ++k) {
            const auto& ser = r.series[k];
            out += fmt::format("{}\n      {}: {{\"columns\": [", k ? "," : "", json_string(ser.name));
            for (std::size_t c = 0; c < ser.columns.size(); ++c) out += (c ? ", " : "") + json_string(ser.columns[c]);
            out += "]";
            if (!ser.doc.empty()) out += ", \"doc\": " + json_string(ser.doc);
            if (!ser.plot.empty()) out += ", \"plot\": " + plot_json(ser.plot);
            out += "}";
        }
        out += r.series.empty() ? "},\n" : "\n    },\n";
        out += "    \"warnings\": [";
        for (std::size_t k = 0; k < r.warnings.size(); ++k) out += (k ? ", " : "") + json_string(r.warnings[k]);
        out += "]\n  }";
    }
    return out + "\n}\n";
}

std::vector<std::string> write_results(const std::string& dir, const std::vector<Result>& results,
                                       const std::string& provenance_json) {
    namespace fs = std::filesystem;
    std::vector<std::string> files;
    for (const auto& r : results)
        for (const auto& s : r.series) {
            std::string csv = fmt::format("{}\n", fmt::join(s.columns, ","));
            for (const auto& row : s.rows) csv += fmt::format("{}\n", fmt::join(row, ","));
            const std::string file = (fs::path(dir) / (r.metric + "_" + s.name + ".csv")).string();
            write_file_atomically(file, csv);
            files.push_back(file);
        }
    const std::string json = (fs::path(dir) / "results.json").string();
    write_file_atomically(json, results_json(results, provenance_json));
    files.push_back(json);
    return files;
}

}  // namespace packlab
