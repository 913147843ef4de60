#include "packlab/study_results.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "packlab/error.hpp"
#include "packlab/run_folder.hpp"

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

}  // namespace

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
                if (scalar.is_object() && scalar.contains("value") && scalar["value"].is_number())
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
        j["points"].push_back(std::move(p));
    }
    auto fits = nlohmann::ordered_json::parse(fits_json, nullptr, false);
    j["fits"] = fits.is_object() ? fits : nlohmann::ordered_json::object();
    return j.dump(2) + "\n";
}

}  // namespace packlab
