// results.json + DIR/<metric>_<series>.csv back into Results.
#include "packlab/render/results_reader.hpp"

#include "detail.hpp"
#include "packlab/render/csv_text.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "packlab/error.hpp"
#include "packlab/render/chart.hpp"

namespace packlab::render {

namespace fs = std::filesystem;

namespace {

std::vector<std::string> split_csv_line(const std::string& line) {
    std::vector<std::string> fields;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) fields.push_back(cell);
    if (!line.empty() && line.back() == ',') fields.emplace_back();  // a trailing empty field
    return fields;
}

}  // namespace

CsvText read_csv_text(const std::string& path, const std::string& cannot_read, const std::string& no_header) {
    std::ifstream in(path);
    if (!in) throw UserError(fmt::format("{}: {}", path, cannot_read));
    std::string line;
    if (!std::getline(in, line) || line.empty()) throw UserError(fmt::format("{}: {}", path, no_header));
    if (line.back() == '\r') line.pop_back();
    CsvText text;
    text.header = split_csv_line(line);
    int line_no = 1;
    while (std::getline(in, line)) {
        ++line_no;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.empty()) continue;
        auto fields = split_csv_line(line);
        if (fields.size() != text.header.size())
            throw UserError(fmt::format("{}:{}: {} fields, the header has {}", path, line_no, fields.size(),
                                        text.header.size()));
        text.rows.push_back({line_no, std::move(fields)});
    }
    return text;
}

double detail::csv_number(const std::string& path, int line, const std::string& field, const std::string& column) {
    char* end = nullptr;
    const double v = std::strtod(field.c_str(), &end);
    if (field.empty() || end != field.c_str() + field.size())
        throw UserError(fmt::format("{}:{}: '{}' in column '{}' is not a number", path, line, field, column));
    return v;
}
using json = nlohmann::ordered_json;  // keeps the file's order of metrics, fits, parameters

namespace {

json parse(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw UserError(fmt::format("{}: cannot read the results file (missing or unreadable)", path));
    std::stringstream ss;
    ss << in.rdbuf();
    try {
        json j = json::parse(ss.str());
        if (!j.is_object()) throw UserError(fmt::format("{}: not a packlab results file (the top level is not an object)", path));
        return j;
    } catch (const json::exception& e) {
        throw UserError(fmt::format("{}: not valid JSON: {}", path, e.what()));
    }
}

double number(const json& j, const char* key) {
    if (!j.is_object() || !j.contains(key) || j[key].is_null()) return NAN;
    if (!j[key].is_number()) throw std::runtime_error(fmt::format("'{}' is not a number", key));
    return j[key].get<double>();
}

ResultSeries read_csv(const std::string& path, const std::string& name) {
    const CsvText text = read_csv_text(path, "cannot read the series file", "empty series file (no header)");
    ResultSeries s;
    s.name = name;
    s.columns = text.header;
    for (const auto& r : text.rows) {
        std::vector<double> row;
        row.reserve(r.fields.size());
        for (std::size_t c = 0; c < r.fields.size(); ++c) row.push_back(detail::csv_number(path, r.line, r.fields[c], s.columns[c]));
        s.rows.push_back(std::move(row));
    }
    return s;
}

std::string text(const json& j, const char* key) {
    if (!j.contains(key)) return "";
    if (!j[key].is_string()) throw std::runtime_error(fmt::format("'{}' is not a string", key));
    return j[key].get<std::string>();
}

bool flag(const json& j, const char* key) {
    if (!j.contains(key)) return false;
    if (!j[key].is_boolean()) throw std::runtime_error(fmt::format("'{}' is not true or false", key));
    return j[key].get<bool>();
}

// results.json's "plot" object of a series (result_io.cpp writes it; docs/results.md names its keys).
PlotHints read_plot(const json& j) {
    if (!j.is_object()) throw std::runtime_error("'plot' is not an object");
    PlotHints h;
    h.x = text(j, "x");
    if (j.contains("y")) {
        if (!j["y"].is_array()) throw std::runtime_error("'plot.y' is not an array");
        for (const auto& jl : j["y"]) {
            if (!jl.is_object()) throw std::runtime_error("an entry of 'plot.y' is not an object");
            PlotLine l;
            l.column = text(jl, "column");
            if (l.column.empty()) throw std::runtime_error("an entry of 'plot.y' has no 'column'");
            l.label = text(jl, "label");
            const std::string style = jl.contains("style") ? text(jl, "style") : "points";
            if (style != "points" && style != "lines" && style != "points+lines")
                throw std::runtime_error(fmt::format("plot style '{}' of column '{}': expected points, lines or "
                                                     "points+lines", style, l.column));
            l.points = style != "lines";
            l.line = style != "points";
            const std::string axis = jl.contains("axis") ? text(jl, "axis") : "left";
            if (axis != "left" && axis != "right")
                throw std::runtime_error(fmt::format("plot axis '{}' of column '{}': expected left or right", axis, l.column));
            l.right_axis = axis == "right";
            l.error = text(jl, "error");
            h.y.push_back(std::move(l));
        }
    }
    h.log_x = flag(j, "log_x");
    h.log_y = flag(j, "log_y");
    h.title = text(j, "title");
    h.x_label = text(j, "x_label");
    h.y_label = text(j, "y_label");
    h.y2_label = text(j, "y2_label");
    h.headline = flag(j, "headline");
    return h;
}

}  // namespace

std::string read_provenance(const std::string& path) {
    const json j = parse(path);
    return j.contains("provenance") ? j["provenance"].dump() : std::string();
}

std::vector<Result> read_results(const std::string& path) {
    const json j = parse(path);
    const fs::path dir = fs::path(path).parent_path().empty() ? fs::path(".") : fs::path(path).parent_path();

    std::vector<std::string> metrics;
    for (auto it = j.begin(); it != j.end(); ++it)
        if (it.key() != "provenance") metrics.push_back(it.key());

    // CSV files beside the JSON.
    std::vector<std::string> csvs;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec))
        if (e.is_regular_file() && e.path().extension() == ".csv") csvs.push_back(e.path().filename().string());
    std::sort(csvs.begin(), csvs.end());

    std::vector<Result> out;
    for (const auto& m : metrics) {
        const json& jm = j[m];
        if (!jm.is_object()) throw UserError(fmt::format("{}: '{}' is not an object of results", path, m));
        Result r;
        r.metric = m;
        try {
            for (auto it = jm.begin(); it != jm.end(); ++it) {
                const json& v = it.value();
                if (it.key() == "fits" || it.key() == "warnings" || it.key() == "series" || !v.is_object() ||
                    !v.contains("value"))
                    continue;
                ResultScalar s;
                s.name = it.key();
                s.value = number(v, "value");
                s.error = number(v, "error");
                if (std::isnan(s.error) && !v.contains("error")) s.error = 0.0;
                s.unit = v.contains("unit") && v["unit"].is_string() ? v["unit"].get<std::string>() : "";
                r.scalars.push_back(std::move(s));
            }
            if (jm.contains("warnings") && jm["warnings"].is_array())
                for (const auto& w : jm["warnings"])
                    if (w.is_string()) r.warnings.push_back(w.get<std::string>());
        } catch (const std::exception& e) {
            throw UserError(fmt::format("{}: metric '{}': {}", path, m, e.what()));
        }
        // Series: <metric>_<name>.csv, unless the file belongs to a longer metric name.
        const std::string prefix = m + "_";
        for (const auto& f : csvs) {
            if (f.rfind(prefix, 0) != 0) continue;
            bool other = false;
            for (const auto& m2 : metrics)
                if (m2.size() > m.size() && f.rfind(m2 + "_", 0) == 0) other = true;
            if (other) continue;
            const std::string name = f.substr(prefix.size(), f.size() - prefix.size() - 4);
            if (name.empty()) continue;
            r.series.push_back(read_csv((dir / f).string(), name));
        }
        // Each series' doc and plot hints (files from before the hints have none: generic drawing).
        if (jm.contains("series")) {
            const json& js = jm["series"];
            if (!js.is_object()) throw UserError(fmt::format("{}: metric '{}': 'series' is not an object", path, m));
            for (auto& s : r.series) {
                if (!js.contains(s.name) || !js[s.name].is_object()) continue;
                const json& one = js[s.name];
                try {
                    s.doc = text(one, "doc");
                    if (one.contains("plot")) s.plot = read_plot(one["plot"]);
                } catch (const std::exception& e) {
                    throw UserError(fmt::format("{}: metric '{}', series '{}': {}", path, m, s.name, e.what()));
                }
            }
        }
        // Fits, in file order.
        if (jm.contains("fits")) {
            const json& jf = jm["fits"];
            if (!jf.is_object()) throw UserError(fmt::format("{}: metric '{}': 'fits' is not an object", path, m));
            for (auto it = jf.begin(); it != jf.end(); ++it) {
                const json& v = it.value();
                ResultFit f;
                f.name = it.key();
                try {
                    f.model = v.value("model", "");
                    f.series = v.value("series", "");
                    f.x_column = text(v, "x");
                    f.y_column = text(v, "y");
                    f.r2 = number(v, "r2");
                    if (v.contains("parameters") && v["parameters"].is_object())
                        for (auto p = v["parameters"].begin(); p != v["parameters"].end(); ++p) {
                            f.parameter_names.push_back(p.key());
                            f.parameters.push_back(number(p.value(), "value"));
                            f.errors.push_back(number(p.value(), "error"));
                        }
                } catch (const std::exception& e) {
                    throw UserError(fmt::format("{}: metric '{}', fit '{}': {}", path, m, f.name, e.what()));
                }
                const ResultSeries* s = nullptr;
                for (const auto& ser : r.series)
                    if (ser.name == f.series) s = &ser;
                // Files from before fits named their columns: the series' first two.
                if (f.x_column.empty() && s && s->columns.size() >= 2) f.x_column = s->columns[0], f.y_column = s->columns[1];
                if (s) {
                    int xc = -1;
                    for (std::size_t c = 0; c < s->columns.size(); ++c)
                        if (s->columns[c] == f.x_column) xc = static_cast<int>(c);
                    if (xc >= 0) {
                        std::vector<double> x;
                        for (const auto& row : s->rows) x.push_back(row[xc]);
                        f.curve = evaluate_fit(f, x);
                    }
                }
                r.fits.push_back(std::move(f));
            }
        }
        out.push_back(std::move(r));
    }
    return out;
}

}  // namespace packlab::render
