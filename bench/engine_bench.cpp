// Google Benchmark of packlab::Engine on the peer workloads (shared/bench/peers: dense.data and
// loose.data, 16000 bidisperse spheres), in particle-steps per second. See bench/README.md.
//
// Benchmarks: engine/<workload>/<model>/steps:<N>/threads:<T>, and neighbor_build/<workload>/threads:<T>
// (one build_neighbor_list call on the workload, as every rebuild makes it).
//   workload  dense | loose
//   model     peer  = the LAMMPS gran/hooke model of lammps_bench.lmp (K = 1e4, gamma_n = 50, no local damping)
//             local = ours: local damping alpha = 0.7, no viscous normal damping
//   steps     steps per iteration (default 5000, as in bench/peers.sh; change with --steps=N)
//   threads   OpenMP threads (1 and 2)
// Each iteration starts a fresh Engine from the file (construction, which builds the first
// neighbour list, is not timed, like LAMMPS's setup is not in its loop time) and runs N steps.
#include <benchmark/benchmark.h>
#include <omp.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "packlab/engine.hpp"
#include "packlab/neighbor_list.hpp"
#include "packlab/scene.hpp"
#include "packlab/simulation.hpp"

#ifndef PACKLAB_PEERS_DIR
#error "PACKLAB_PEERS_DIR must be defined (bench/CMakeLists.txt)"
#endif
#ifndef PACKLAB_BENCH_SCENES_DIR
#error "PACKLAB_BENCH_SCENES_DIR must be defined (bench/CMakeLists.txt)"
#endif

namespace {

std::int64_t g_steps = 5000;

struct Workload {
    packlab::Scene scene;
    packlab::State state;
};

// The scene of bench/scenes/<name>.toml with its start packing pointed at PACKLAB_PEERS_DIR, and
// for model "local" local damping 0.7 instead of the viscous normal damping.
Workload load(const std::string& name, bool local) {
    const std::string data = std::string(PACKLAB_PEERS_DIR) + "/" + name + ".data";
    if (!std::filesystem::exists(data)) throw std::runtime_error("peer workload " + data + " is absent");
    std::vector<std::string> overrides = {"start.packing=\"" + data + "\""};
    if (local) overrides.emplace_back("damping.local=0.7");
    Workload w{packlab::load_scene(std::string(PACKLAB_BENCH_SCENES_DIR) + "/" + name + ".toml", overrides), {}};
    if (local)
        for (auto& law : w.scene.engine.laws) law.viscous_normal = 0.0;
    w.state = packlab::initial_state(w.scene);
    return w;
}

void bm_engine(benchmark::State& st, const std::string& name, bool local, std::int64_t steps, int threads) {
    std::optional<Workload> w;
    try {
        w = load(name, local);
    } catch (const std::exception& e) {
        st.SkipWithError(e.what());
        return;
    }
    omp_set_num_threads(threads);
    const auto n = static_cast<double>(w->state.size());
    std::optional<packlab::Engine> engine;
    std::int64_t rebuilds = 0;
    for (auto _ : st) {
        st.PauseTiming();
        engine.reset();
        engine.emplace(w->scene.engine, w->state);
        const std::int64_t rebuilds0 = engine->rebuilds();
        st.ResumeTiming();
        engine->run(steps);
        benchmark::ClobberMemory();
        rebuilds = engine->rebuilds() - rebuilds0;
    }
    const packlab::Diagnostics d = engine->diagnostics();
    st.counters["p_steps_per_s"] =
        benchmark::Counter(n * static_cast<double>(steps), benchmark::Counter::kIsIterationInvariantRate);
    st.counters["particles"] = n;
    st.counters["threads"] = omp_get_max_threads();
    st.counters["rebuilds"] = static_cast<double>(rebuilds);
    // The physics check against LAMMPS's thermo output (bench/README.md): touching pairs and
    // kinetic energy (reduced units = LAMMPS lj units for these scenes) after the last iteration.
    st.counters["contacts"] = static_cast<double>(d.contacts);
    st.counters["ke"] = d.kinetic_energy * w->scene.units.energy();
    st.SetLabel(local ? "local damping 0.7" : "peer model: gamma_n 50");
}

// The neighbour-list build on its own (build_neighbor_list, as Engine::rebuild calls it) on the
// workload's particles in the order the engine keeps them (sorted by cell at construction).
void bm_neighbor_build(benchmark::State& st, const std::string& name, int threads) {
    std::optional<Workload> w;
    try {
        w = load(name, false);
    } catch (const std::exception& e) {
        st.SkipWithError(e.what());
        return;
    }
    omp_set_num_threads(threads);
    const packlab::Engine engine(w->scene.engine, w->state);
    const packlab::State& s = engine.state();
    packlab::PairTable pairs;
    pairs.n_species = static_cast<int>(w->scene.engine.species.size());
    pairs.listed.assign(static_cast<std::size_t>(pairs.n_species * pairs.n_species), 0);
    for (std::size_t p = 0; p < pairs.listed.size(); ++p) pairs.listed[p] = w->scene.engine.laws[p].present ? 1 : 0;
    // In the engine's layout: its force kernel's group width (uniform law: no pair types).
    const packlab::ForceKernel kernel = engine.force_kernel();
    const int width = kernel == packlab::ForceKernel::avx512 ? 8 : kernel == packlab::ForceKernel::avx2 ? 4 : 1;
    packlab::GroupedNeighborList list;
    for (auto _ : st) {
        packlab::build_neighbor_list(s, engine.box(), w->scene.engine.skin, pairs, width, false, list, threads > 1);
        benchmark::DoNotOptimize(list.neighbors.data());
    }
    std::int64_t listed = 0;
    for (const std::int32_t c : list.count) listed += c;
    st.counters["pairs"] = static_cast<double>(listed / 2);
    st.counters["particles_per_s"] =
        benchmark::Counter(static_cast<double>(s.size()), benchmark::Counter::kIsIterationInvariantRate);
}

// OpenMP's default spin-waiting is ~10x slower when another process holds the other core
// (shared/docs/PERFORMANCE.md); libgomp reads OMP_WAIT_POLICY when it is loaded, so set it by
// re-executing ourselves, like the packlab CLI does. A user's own setting wins.
void ensure_passive_wait(char** argv) {
    if (std::getenv("OMP_WAIT_POLICY") != nullptr) return;
    setenv("OMP_WAIT_POLICY", "passive", 1);
    execv("/proc/self/exe", argv);
}

}  // namespace

int main(int argc, char** argv) {
    ensure_passive_wait(argv);
    // Our own flag, --steps=N, taken out before Google Benchmark sees the command line.
    std::vector<char*> args;
    for (int k = 0; k < argc; ++k) {
        if (k > 0 && std::strncmp(argv[k], "--steps=", 8) == 0) {
            g_steps = std::atoll(argv[k] + 8);
            if (g_steps <= 0) {
                std::fprintf(stderr, "packlab_bench: --steps must be a positive integer\n");
                return 2;
            }
            continue;
        }
        args.push_back(argv[k]);
    }
    int n_args = static_cast<int>(args.size());
    args.push_back(nullptr);
    for (const char* name : {"dense", "loose"})
        for (const bool local : {false, true})
            for (const int threads : {1, 2}) {
                const std::string id = std::string("engine/") + name + (local ? "/local" : "/peer") +
                                       "/steps:" + std::to_string(g_steps) + "/threads:" + std::to_string(threads);
                benchmark::RegisterBenchmark(id.c_str(), bm_engine, std::string(name), local, g_steps, threads)
                    ->Unit(benchmark::kSecond)
                    ->UseRealTime()
                    ->MeasureProcessCPUTime();
            }
    for (const char* name : {"dense", "loose"})
        for (const int threads : {1, 2}) {
            const std::string id = std::string("neighbor_build/") + name + "/threads:" + std::to_string(threads);
            benchmark::RegisterBenchmark(id.c_str(), bm_neighbor_build, std::string(name), threads)
                ->Unit(benchmark::kMillisecond)
                ->UseRealTime()
                ->MeasureProcessCPUTime();
        }
    benchmark::Initialize(&n_args, args.data());
    if (benchmark::ReportUnrecognizedArguments(n_args, args.data())) return 1;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
