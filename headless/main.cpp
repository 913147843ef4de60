// packlab: the headless command line (run scenes; later analyze, render, describe, list).
#include <CLI/CLI.hpp>
#include <cstdlib>
#include <fmt/format.h>
#include <iostream>
#include <omp.h>
#include <unistd.h>

#include "packlab/error.hpp"
#include "packlab/scene.hpp"
#include "packlab/simulation.hpp"

namespace {

// OpenMP's default spin-waiting is ~10x slower when another process holds the second core
// (PERFORMANCE.md). libgomp reads OMP_WAIT_POLICY once, when it is loaded, so the only way to set
// it for our own process is to re-execute ourselves with it set. A user's own setting wins.
void ensure_passive_wait(char** argv) {
    if (std::getenv("OMP_WAIT_POLICY") != nullptr) return;
    setenv("OMP_WAIT_POLICY", "passive", 1);
    execv("/proc/self/exe", argv);
    // If re-exec is impossible, carry on with the default policy: only speed is affected.
}

packlab::ProgressFn make_progress() {
    const bool terminal = isatty(STDERR_FILENO) != 0;
    return [terminal](const std::string& stage, std::int64_t step, std::int64_t of, const packlab::Diagnostics& d,
                      double wall) {
        const double eta = step > 0 ? wall * static_cast<double>(of - step) / static_cast<double>(step) : 0.0;
        const std::string line = fmt::format("{}: step {}/{}  KE {:.3e}  contacts {}  max overlap {:.3e}  ETA {:.0f} s",
                                             stage, step, of, d.kinetic_energy, d.contacts, d.max_overlap, eta);
        if (terminal) std::cerr << "\r\033[K" << line << (step == of ? "\n" : "") << std::flush;
        else std::cerr << line << "\n";
    };
}

int run_command(const std::string& scene_path, const std::string& out_dir, const std::vector<std::string>& sets,
                int threads) {
    const packlab::Scene scene = packlab::load_scene(scene_path, sets);
    const int n_threads = threads > 0 ? threads : scene.threads;
    if (n_threads > 0) omp_set_num_threads(n_threads);
    std::cout << fmt::format("threads: {}\n", omp_get_max_threads());
    packlab::run_plain_job(scene, out_dir, make_progress(), std::cout);
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    ensure_passive_wait(argv);
    CLI::App app{"packlab: porous random sphere packings by void expansion, and their degree of heterogeneity"};
    app.require_subcommand(1);
    std::string scene_path, out_dir;
    std::vector<std::string> sets;
    int threads = 0;
    CLI::App* run = app.add_subcommand("run", "run a scene and write its outputs into a folder");
    run->add_option("scene", scene_path, "scene file (TOML)")->required();
    run->add_option("-o,--output", out_dir, "output folder (created if missing)")->required();
    run->add_option("--set", sets, "override a scene value: KEY=VALUE in TOML syntax, e.g. relax.steps=500 (repeatable)");
    run->add_option("--threads", threads, "OpenMP threads (0 = the scene's, else all cores)");
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int code = app.exit(e);
        return code == 0 ? 0 : packlab::exit_user_error;
    }
    try {
        if (*run) return run_command(scene_path, out_dir, sets, threads);
    } catch (const packlab::UserError& e) {
        std::cerr << "packlab: error: " << e.what() << "\n";
        return packlab::exit_user_error;
    } catch (const packlab::NumericalError& e) {
        std::cerr << "packlab: numerical error: " << e.what() << "\n";
        return packlab::exit_numerical_error;
    } catch (const std::exception& e) {
        std::cerr << "packlab: internal error: " << e.what() << "\n";
        return 1;
    }
    return 0;
}
