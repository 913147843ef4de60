// results.json and series CSVs.
#include "packlab/result_io.hpp"

#include <filesystem>
#include <fmt/format.h>

#include "packlab/json.hpp"
#include "packlab/packing.hpp"

namespace packlab {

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
            out += fmt::format("{}\n      {}: {{\"model\": {}, \"series\": {}, \"r2\": {}, \"parameters\": {{", k ? "," : "",
                               json_string(f.name), json_string(f.model), json_string(f.series), json_number(f.r2));
            for (std::size_t p = 0; p < f.parameter_names.size(); ++p)
                out += fmt::format("{}{}: {{\"value\": {}, \"error\": {}}}", p ? ", " : "", json_string(f.parameter_names[p]),
                                   json_number(f.parameters[p]), json_number(p < f.errors.size() ? f.errors[p] : 0.0));
            out += "}}";
        }
        out += r.fits.empty() ? "},\n" : "\n    },\n";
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
