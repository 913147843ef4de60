// packlab_accuracy_metric: one metric on one packing, for many parameter sets, each timed
// (bench/accuracy.sh). The packing is read and the plugins are loaded once; then every line of
// stdin is a parameter set in TOML syntax (`samples = 10000, seed = 3`, or empty for the
// defaults), and for each the metric is computed and one JSON line is printed:
//   {"params": "...", "wall_s": 0.123, "scalars": {"a": {"value": ..., "error": ...}, ...}}
// wall_s is the compute() call alone (steady clock): no process start, no file reading.
// Exit 2 for bad arguments or parameters, 3 for a computation that degenerates, 1 otherwise.
#include <omp.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <string>
#include <toml++/toml.h>

#include "packlab/error.hpp"
#include "packlab/metric.hpp"
#include "packlab/packing.hpp"
#include "packlab/plugin_loader.hpp"
#include "packlab/registry.hpp"

namespace {

std::string json_number(double v) {
    if (!(v == v) || v > 1.7e308 || v < -1.7e308) return "null";
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
}

std::string json_string(const std::string& s) {
    std::string out = "\"";
    for (char c : s) {
        if (c == '"' || c == '\\') out += '\\';
        if (c == '\n') { out += "\\n"; continue; }
        out += c;
    }
    return out + "\"";
}

}  // namespace

int main(int argc, char** argv) {
    // Passive OpenMP waiting, as the packlab CLI does (a busy other core makes spinning slow).
    if (std::getenv("OMP_WAIT_POLICY") == nullptr) {
        setenv("OMP_WAIT_POLICY", "passive", 1);
        execv("/proc/self/exe", argv);
    }
    if (argc != 3) {
        std::cerr << "usage: packlab_accuracy_metric PACKING METRIC < parameter lines\n";
        return 2;
    }
    try {
        const packlab::Frame frame = packlab::frame_from_packing(packlab::read_packing(argv[1]));
        packlab::Registry registry;
        packlab::discover_plugins({}, registry);
        const std::string metric = argv[2];
        const auto& info = registry.require(packlab::ComponentKind::metric, metric);
        std::string line;
        while (std::getline(std::cin, line)) {
            toml::table table;
            try {
                const toml::table doc = toml::parse("p = {" + line + "}");
                if (const toml::table* t = doc["p"].as_table()) table = *t;
            } catch (const toml::parse_error& e) {
                throw packlab::UserError("parameters '" + line + "': " + std::string(e.description()));
            }
            const packlab::ParamSet params = info.schema.validate(table, "stdin", metric);
            const auto m = registry.make_metric(metric, params);
            const auto t0 = std::chrono::steady_clock::now();
            const packlab::Result r = m->compute(frame);
            const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            std::string out = "{\"params\": " + json_string(line) + ", \"threads\": " +
                              std::to_string(omp_get_max_threads()) + ", \"wall_s\": " + json_number(wall) +
                              ", \"scalars\": {";
            for (std::size_t k = 0; k < r.scalars.size(); ++k)
                out += (k ? ", " : "") + json_string(r.scalars[k].name) + ": {\"value\": " +
                       json_number(r.scalars[k].value) + ", \"error\": " + json_number(r.scalars[k].error) + "}";
            out += "}, \"warnings\": [";
            for (std::size_t k = 0; k < r.warnings.size(); ++k) out += (k ? ", " : "") + json_string(r.warnings[k]);
            out += "]}";
            std::cout << out << std::endl;
        }
    } catch (const packlab::UserError& e) {
        std::cerr << "packlab_accuracy_metric: error: " << e.what() << "\n";
        return 2;
    } catch (const packlab::NumericalError& e) {
        std::cerr << "packlab_accuracy_metric: numerical error: " << e.what() << "\n";
        return 3;
    } catch (const std::exception& e) {
        std::cerr << "packlab_accuracy_metric: internal error: " << e.what() << "\n";
        return 1;
    }
    return 0;
}
