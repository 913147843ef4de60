#include "packlab/study_results.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <nlohmann/json.hpp>
#include <sstream>

#include "packlab/error.hpp"
#include "packlab/run_folder.hpp"
#include "packlab/study_fits.hpp"
#include "packlab/study_reference.hpp"

namespace fs = std::filesystem;

namespace packlab {

namespace {

nlohmann::json read_json(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    if (!in) throw UserError(fmt::format("{}: cannot be read", file.string()));
    std::ostringstream s;
    s << in.rdbuf();
    auto j = nlohmann::json::parse(s.str(), nullptr, false);
    if (!j.is_object()) throw UserError(fmt::format("{}: not a JSON object", file.string()));
    return j;
}

// A literal back to a JSON value: numbers as numbers, TOML strings unquoted.
nlohmann::ordered_json json_of_literal(const std::string& literal) {
    auto j = nlohmann::ordered_json::parse(literal, nullptr, false);
    if (!j.is_discarded()) return j;
    return literal;
}

nlohmann::ordered_json line_json(const LineFit& f) {
    nlohmann::ordered_json j;
    j["slope"] = f.slope;
    j["intercept"] = f.intercept;
    // Errors an exact two-point line cannot have are null, not 0: unknown is not exact.
    j["slope_error"] = f.errors ? nlohmann::ordered_json(f.errors->slope) : nlohmann::ordered_json(nullptr);
    j["intercept_error"] = f.errors ? nlohmann::ordered_json(f.errors->intercept) : nlohmann::ordered_json(nullptr);
    j["covariance"] = f.errors ? nlohmann::ordered_json(f.errors->covariance) : nlohmann::ordered_json(nullptr);
    j["r2"] = f.r2;
    j["points"] = f.points;
    j["weighted"] = f.weighted;
    return j;
}

}  // namespace

std::optional<double> swept_value(const SweepPoint& p, const std::string& key) {
    for (const auto& [k, literal] : p.values)
        if (k == key) {
            try {
                std::size_t used = 0;
                const double v = std::stod(literal, &used);
                if (used == literal.size()) return v;
            } catch (const std::exception&) {
            }
            throw UserError(fmt::format("study: '{}' = {} is not a number", key, literal));
        }
    return std::nullopt;
}

std::map<double, std::vector<StudyPoint>> study_curves(const Study& study, const std::vector<PointSummary>& points,
                                                       const std::string& x_name, const std::string& y_name,
                                                       const std::string& by, bool inverse_y) {
    std::map<double, std::vector<StudyPoint>> out;
    for (const auto& s : points) {
        if (s.runs.empty()) continue;
        const SweepPoint& p = study.points[s.point];
        const auto y = s.values.find(y_name);
        if (y == s.values.end())
            throw UserError(fmt::format("point {} has no scalar '{}'", p.label, y_name));
        std::optional<double> x = swept_value(p, x_name);
        if (!x) {
            const auto xs = s.values.find(x_name);
            if (xs == s.values.end()) throw UserError(fmt::format("point {} has no '{}'", p.label, x_name));
            x = xs->second.mean;
        }
        double group = 0;
        if (!by.empty()) {
            const auto g = swept_value(p, by);
            if (!g) continue;  // a point without that key belongs to no group
            group = *g;
        }
        StudyPoint c{*x, y->second.mean, y->second.sd, y->second.n};
        if (inverse_y) {
            if (c.mean == 0) throw NumericalError(fmt::format("point {}: {} = 0 has no inverse", p.label, y_name));
            c.sd = c.sd / (c.mean * c.mean);
            c.mean = 1.0 / c.mean;
        }
        out[group].push_back(c);
    }
    return out;
}

std::string study_table_csv(const Study& study, const std::vector<PointSummary>& points, const StudyTableSpec& table) {
    // The points the table shows, each with its row value (parsed once), in row order.
    struct Row {
        double value;
        const PointSummary* summary;
    };
    std::vector<Row> rows;
    for (const auto& s : points) {
        if (s.runs.empty()) continue;
        const SweepPoint& p = study.points[s.point];
        const bool passes = std::all_of(table.where.begin(), table.where.end(), [&](const auto& w) {
            return std::find(p.values.begin(), p.values.end(), w) != p.values.end();
        });
        const std::optional<double> value = swept_value(p, table.rows);
        if (passes && value) rows.push_back({*value, &s});
    }
    std::stable_sort(rows.begin(), rows.end(), [](const Row& x, const Row& y) { return x.value < y.value; });
    std::vector<const PointSummary*> shown;
    for (const auto& r : rows) shown.push_back(r.summary);
    // A column gets the published value beside ours when the reference has one for any row.
    std::vector<bool> referenced;
    for (const auto& c : table.columns)
        referenced.push_back(std::any_of(shown.begin(), shown.end(), [&](const PointSummary* s) {
            return reference_value(study.reference, study.points[s->point].values, c) != nullptr;
        }));
    std::string csv = table.rows + ",n";
    for (std::size_t i = 0; i < table.columns.size(); ++i) {
        const std::string& c = table.columns[i];
        csv += "," + c + "," + c + "_sd";
        if (referenced[i]) csv += "," + c + "_paper," + c + "_vs_paper";
    }
    csv += "\n";
    for (const auto& [row_value, s] : rows) {
        const SweepPoint& p = study.points[s->point];
        csv += fmt::format("{},{}", row_value, s->runs.size());
        for (std::size_t i = 0; i < table.columns.size(); ++i) {
            const auto v = s->values.find(table.columns[i]);
            csv += v == s->values.end() ? std::string(",,") : fmt::format(",{},{}", v->second.mean, v->second.sd);
            if (!referenced[i]) continue;
            const ReferenceValue* r = reference_value(study.reference, p.values, table.columns[i]);
            if (!r)
                csv += ",,";
            else if (v == s->values.end())
                csv += fmt::format(",{},", r->value);
            else
                csv += fmt::format(",{},{}", r->value,
                                   compare_with_reference(r->value, v->second.mean, v->second.sd, v->second.n).verdict);
        }
        csv += "\n";
    }
    return csv;
}

std::string study_fits_json(const Study& study, const std::vector<PointSummary>& points,
                            std::vector<std::string>* problems) {
    nlohmann::ordered_json all = nlohmann::ordered_json::object();
    for (const auto& spec : study.fits) {
        auto failed = [&](const std::string& why) {
            if (problems) problems->push_back(fmt::format("fit {}: {}", spec.name, why));
            return nlohmann::ordered_json{{"error", why}};
        };
        const std::string by_name = spec.by.empty() ? std::string() : spec.by.substr(spec.by.rfind('.') + 1);
        try {
            const auto groups = study_curves(study, points, spec.x, spec.y, spec.by, spec.inverse_y || spec.model == "inverse_k_law");
            if (spec.model == "a_extremes") {
                std::vector<ASeries> series;
                for (const auto& [phi, curve] : groups) series.push_back({phi, curve});
                try {
                    const AExtremesFit f = a_extremes(series);
                    nlohmann::ordered_json j;
                    j["x"] = spec.x;
                    j["y"] = spec.y;
                    j["by"] = spec.by;
                    j["a_max"] = line_json(f.a_max);
                    j["a_min"] = line_json(f.a_min);
                    j["delta_a"] = line_json(f.delta_a);
                    j["intersection"] = {{"volume_fraction", f.volume_fraction_0}, {"a", f.a_0}};
                    j["intersection"]["volume_fraction_error"] = nullptr;
                    j["intersection"]["a_error"] = nullptr;
                    if (f.intersection_errors) {
                        j["intersection"]["volume_fraction_error"] = f.intersection_errors->volume_fraction;
                        j["intersection"]["a_error"] = f.intersection_errors->a;
                    }
                    all[spec.name] = j;
                } catch (const NumericalError& e) {
                    all[spec.name] = failed(e.what());
                }
                continue;
            }
            nlohmann::ordered_json list = nlohmann::ordered_json::array();
            for (const auto& [group, curve] : groups) {
                nlohmann::ordered_json j;
                if (!spec.by.empty()) j[by_name] = group;
                j["x"] = spec.x;
                j["y"] = spec.inverse_y || spec.model == "inverse_k_law" ? "1/" + spec.y : spec.y;
                try {
                    if (spec.model == "line") {
                        j.update(line_json(fit_line(curve, spec.name)));
                    } else {
                        const InverseKLawFit f = fit_inverse_k_law(curve);
                        j["estimator"] = spec.y;
                        j["inv_k0"] = f.inv_k0;
                        j["a"] = f.a;
                        j["beta"] = f.beta;
                        j["inv_k0_error"] = f.inv_k0_error;
                        j["a_error"] = f.a_error;
                        j["beta_error"] = f.beta_error;
                        j["r2"] = f.r2;
                        j["points"] = f.points;
                        j["weighted"] = f.weighted;
                    }
                } catch (const NumericalError& e) {
                    j["error"] = e.what();
                    if (problems)
                        problems->push_back(fmt::format("fit {}{}: {}", spec.name,
                                                        spec.by.empty() ? "" : fmt::format(" at {} = {}", by_name, group),
                                                        e.what()));
                }
                list.push_back(std::move(j));
            }
            all[spec.name] = list;
        } catch (const std::exception& e) {  // a scalar the runs do not have, a key that is no number
            all[spec.name] = failed(e.what());
        }
    }
    return all.dump();
}

Aggregate aggregate(const std::vector<double>& values) {
    Aggregate a;
    a.n = values.size();
    if (a.n == 0) return a;
    double sum = 0;
    for (double v : values) {
        if (!std::isfinite(v)) throw NumericalError(fmt::format("study aggregate: a non-finite value ({})", v));
        sum += v;
    }
    a.mean = sum / static_cast<double>(a.n);
    if (a.n > 1) {
        double ss = 0;  // two passes: the deviations from the mean, not sum(x^2) - n mean^2, which cancels
        for (double v : values) ss += (v - a.mean) * (v - a.mean);
        a.sd = std::sqrt(ss / static_cast<double>(a.n - 1));
    }
    return a;
}

std::map<std::string, double> run_scalars(const std::string& run_dir) {
    std::map<std::string, double> out;
    const fs::path dir(run_dir);
    std::error_code ec;
    if (fs::is_regular_file(dir / "results.json", ec)) {
        const auto results = read_json(dir / "results.json");
        for (const auto& [metric, body] : results.items()) {
            if (metric == "provenance" || !body.is_object()) continue;
            for (const auto& [name, scalar] : body.items())
                if (name != "fits" && name != "series" && scalar.is_object() && scalar.contains("value") && scalar["value"].is_number())
                    out[metric + "." + name] = scalar["value"].get<double>();
        }
    }
    if (fs::is_regular_file(dir / run_json_file, ec)) {
        const auto run = read_json(dir / run_json_file);
        const std::string protocol = run.value("protocol", std::string("run"));
        for (const char* section : {"result", "timings"})
            if (run.contains(section) && run[section].is_object())
                for (const auto& [name, v] : run[section].items())
                    if (v.is_number()) out[protocol + "." + name] = v.get<double>();
    }
    return out;
}

std::vector<PointSummary> summarise_study(const Study& study, const std::string& dir) {
    std::vector<PointSummary> out(study.points.size());
    std::vector<std::map<std::string, std::vector<double>>> samples(study.points.size());
    for (std::size_t p = 0; p < out.size(); ++p) out[p].point = p;
    for (const auto& run : study.runs()) {
        const fs::path folder = fs::path(dir) / run.folder;
        if (inspect_folder(folder.string()).state != "finished") {
            out[run.point].unfinished.push_back(run.folder);
            continue;
        }
        out[run.point].runs.push_back(run.folder);
        for (const auto& [name, value] : run_scalars(folder.string())) samples[run.point][name].push_back(value);
    }
    for (std::size_t p = 0; p < out.size(); ++p)
        for (const auto& [name, values] : samples[p]) {
            try {
                out[p].values[name] = aggregate(values);
            } catch (const NumericalError& e) {
                throw NumericalError(fmt::format("study {}: point {}: {}: {}", study.name, study.points[p].label, name,
                                                 e.what()));
            }
        }
    return out;
}

std::string study_json(const Study& study, const std::vector<PointSummary>& points, const std::string& fits_json) {
    nlohmann::ordered_json j;
    j["study"] = study.name;
    j["scene"] = study.scene_path;
    j["seeds"] = study.seeds;
    j["keys"] = study.keys;
    if (!study.reference.path.empty())
        j["reference"] = {{"file", study.reference.path}, {"source", study.reference.source}};
    j["points"] = nlohmann::ordered_json::array();
    for (const auto& s : points) {
        nlohmann::ordered_json p;
        p["label"] = study.points[s.point].label;
        p["set"] = nlohmann::ordered_json::object();
        for (const auto& [key, literal] : study.points[s.point].values) p["set"][key] = json_of_literal(literal);
        p["runs"] = s.runs;
        p["unfinished"] = s.unfinished;
        p["n"] = s.runs.size();
        p["mean"] = nlohmann::ordered_json::object();
        p["sd"] = nlohmann::ordered_json::object();
        for (const auto& [name, a] : s.values) {
            p["mean"][name] = a.mean;
            p["sd"][name] = a.sd;
        }
        // The published values for this point, each beside ours with the seeds' spread as the yardstick.
        nlohmann::ordered_json ref = nlohmann::ordered_json::object();
        for (const auto& r : study.reference.values) {
            if (ref.contains(r.scalar) || reference_value(study.reference, study.points[s.point].values, r.scalar) != &r)
                continue;
            nlohmann::ordered_json e;
            e["value"] = r.value;
            e["table"] = r.table;
            const auto ours = s.values.find(r.scalar);
            if (ours != s.values.end()) {
                const auto c = compare_with_reference(r.value, ours->second.mean, ours->second.sd, ours->second.n);
                e["z"] = c.z ? nlohmann::ordered_json(*c.z) : nlohmann::ordered_json(nullptr);
                e["verdict"] = c.verdict;
            } else {
                e["z"] = nullptr;
                e["verdict"] = "not computed by these runs";
            }
            ref[r.scalar] = std::move(e);
        }
        if (!ref.empty()) p["reference"] = std::move(ref);
        j["points"].push_back(std::move(p));
    }
    auto fits = nlohmann::ordered_json::parse(fits_json, nullptr, false);
    j["fits"] = fits.is_object() ? fits : nlohmann::ordered_json::object();
    return j.dump(2) + "\n";
}

}  // namespace packlab
