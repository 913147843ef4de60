// Google Benchmark of the four DOH metrics on an 8000-sphere jammed packing (the structural
// particles of the peer workload dense.data), through the plugin loader as `packlab analyze` does.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <unistd.h>

#include "packlab/analysis.hpp"
#include "packlab/packing.hpp"
#include "packlab/plugin_loader.hpp"

namespace {

const packlab::Packing& structural_packing() {
    static const packlab::Packing packing = [] {
        packlab::Packing all = packlab::read_packing(std::string(PACKLAB_PEERS_DIR) + "/dense.data");
        packlab::Packing out;
        out.box_edge = all.box_edge;
        out.species_names = {"structural"};
        for (const auto& p : all.particles)
            if (p.species == 0) out.particles.push_back(p);
        return out;
    }();
    return packing;
}

const packlab::Registry& registry() {
    static const packlab::Registry r = [] {
        packlab::Registry reg;
        packlab::discover_plugins({}, reg);
        return reg;
    }();
    return r;
}

void metric(benchmark::State& state, const char* name) {
    const auto& packing = structural_packing();
    auto requests = packlab::default_metric_requests(registry(), {name});
    if (std::string(name) == "pore_size") requests[0].params.set("samples", std::int64_t{1000000}, true);
    for (auto _ : state) benchmark::DoNotOptimize(packlab::run_metrics(registry(), packing, requests));
    state.counters["particles"] = static_cast<double>(packing.particles.size());
}

}  // namespace

BENCHMARK_CAPTURE(metric, pore_size_1e6, "pore_size")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(metric, density_fluctuation, "density_fluctuation")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(metric, voronoi, "voronoi")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(metric, coordination, "coordination")->Unit(benchmark::kMillisecond)->UseRealTime();

int main(int argc, char** argv) {
    // Passive OpenMP waiting, as the CLI sets it (PERFORMANCE.md).
    if (std::getenv("OMP_WAIT_POLICY") == nullptr) {
        setenv("OMP_WAIT_POLICY", "passive", 1);
        execv("/proc/self/exe", argv);
    }
    benchmark::Initialize(&argc, argv);
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
