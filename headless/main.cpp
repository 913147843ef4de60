// packlab: the headless command line: run scenes (plain jobs or plugin protocols) and write their
// report, analyze packings, render slices and charts (OSMesa, no display), list the loaded
// components, describe their parameters.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <iostream>
#include <omp.h>
#include <sstream>
#include <unistd.h>

#include "packlab/analysis.hpp"
#include "packlab/error.hpp"
#include "packlab/json.hpp"
#include "packlab/result_io.hpp"
#include "packlab/force_kernel.hpp"
#include "packlab/version.hpp"
#include "packlab/packing.hpp"
#include "packlab/plugin_loader.hpp"
#include "packlab/protocol.hpp"
#include "packlab/provenance.hpp"
#include "packlab/registry.hpp"
#include "packlab/run_folder.hpp"
#include "packlab/scene.hpp"
#include "packlab/scene_run.hpp"
#include "packlab/simulation.hpp"
#include "engine_commands.hpp"
#include "study_command.hpp"
#include "vtk_output.hpp"
#ifdef PACKLAB_HAVE_RENDER
#include "convert_command.hpp"
#endif
#ifdef PACKLAB_HAVE_RENDER
#include "render_args.hpp"
#include "render_module.hpp"
#include "report.hpp"
#endif

namespace fs = std::filesystem;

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

// ---- stop requests (Ctrl-C, SIGTERM) during a protocol run ----------------------------------------

std::atomic<bool> g_stop_requested{false};
static_assert(std::atomic<bool>::is_always_lock_free);

extern "C" void on_stop_signal(int sig) {
    if (g_stop_requested.load()) {  // the second one: give up now, the default way
        std::signal(sig, SIG_DFL);
        std::raise(sig);
        return;
    }
    g_stop_requested.store(true);
    static const char msg[] = "\npacklab: stop requested; stopping at the next safe point (again to kill)\n";
    const ssize_t ignored = write(STDERR_FILENO, msg, sizeof msg - 1);
    (void)ignored;
}

// Installs the handlers for its lifetime, restores the previous ones after.
class StopSignals {
public:
    StopSignals() {
        struct sigaction sa {};
        sa.sa_handler = on_stop_signal;
        sigemptyset(&sa.sa_mask);
        sa.sa_flags = SA_RESTART;
        sigaction(SIGINT, &sa, &m_old_int);
        sigaction(SIGTERM, &sa, &m_old_term);
    }
    ~StopSignals() {
        sigaction(SIGINT, &m_old_int, nullptr);
        sigaction(SIGTERM, &m_old_term, nullptr);
    }
    StopSignals(const StopSignals&) = delete;
    StopSignals& operator=(const StopSignals&) = delete;

private:
    struct sigaction m_old_int {}, m_old_term {};
};

// ---- run ------------------------------------------------------------------------------------------

// OpenMP threads: 0 (the default: the scene's, else every core), or 1 up to 4 x the cores. More
// overflows libgomp's thread stacks (a crash, not a speed-up); negative counts mean nothing.
void check_thread_count(int n, const std::string& where) {
    const int bound = 4 * std::max(omp_get_num_procs(), 1);
    if (n < 0 || n > bound)
        throw packlab::UserError(fmt::format("{} = {}: allowed 1 to {} (4 x the {} cores), or 0 for the default", where,
                                             n, bound, omp_get_num_procs()));
}

struct RunArgs {
    std::string scene_path, out_dir, resume_dir;
    bool no_report = false;  // skip slice.png, the charts and index.html (sweeps, benchmarks)
    bool force = false;      // replace a previous run in the output folder
    std::vector<std::string> sets;
    int threads = 0;
    std::string engine;  // "" = packlab's own; "lammps" = export, mpirun, import (engine_commands.hpp)
    int ranks = 1;       // MPI ranks with --engine
};


// Prints each result's scalars, one line each: what a user wants to see at the end of a run.
void print_results(const std::vector<packlab::Result>& results) {
    for (const auto& r : results) {
        std::cout << r.metric << ":\n";
        for (const auto& s : r.scalars)
            std::cout << fmt::format("  {:<24} {:<14.6g} +- {:<10.3g} {}\n", s.name, s.value, s.error,
                                     s.unit == "1" ? "" : s.unit);
        for (const auto& w : r.warnings) std::cout << "  warning: " << w << "\n";
    }
}

// The last step of a run: the report (slice.png, a chart per metric, index.html) in DIR. The data
// outputs are complete by now; a report that cannot be drawn is an error (exit 3) that says so.
int finish_run(const packlab::Scene& scene, const packlab::Registry& registry, const packlab::Packing& packing,
               std::vector<packlab::Result> results, const std::string& out_dir) {
#ifdef PACKLAB_HAVE_RENDER
    packlab::headless::ReportInput report;
    for (const auto& p : registry.plugins()) report.plugins.push_back(p.id + " " + p.version);
    report.out_dir = out_dir;
    report.scene_path = scene.path;
    report.scene_name = scene.name;
    report.seed = scene.seed;
    report.packing = &packing;
    report.results = std::move(results);
    std::cout.flush();
    try {
        packlab::headless::render_module().write_run_report(report, std::cout);
    } catch (const std::exception& e) {
        std::cout.flush();
        std::cerr << fmt::format("packlab: error: the run report could not be written: {}\n"
                                 "packlab: the run's data outputs in {} are complete; only the report is missing or "
                                 "incomplete (exit {})\n",
                                 e.what(), out_dir, packlab::exit_numerical_error);
        return packlab::exit_numerical_error;
    }
    std::cout << "report: " << (fs::path(out_dir) / "index.html").string() << "\n";
#else
    (void)scene;
    (void)registry;
    (void)packing;
    (void)results;
    (void)out_dir;
#endif
    return 0;
}

int run_command(const RunArgs& args, const std::vector<std::string>& plugin_files) {
    RunArgs a = args;
    const bool resuming = !a.resume_dir.empty();
    if (resuming && !a.engine.empty())
        throw packlab::UserError("--resume with --engine: a LAMMPS deck has no checkpoint; run the same command "
                                 "again (a deck LAMMPS finished is imported, not run again)");
    if (resuming) {
        auto same_folder = [](const std::string& x, const std::string& y) {
            std::error_code e1, e2;
            const fs::path px = fs::weakly_canonical(x, e1), py = fs::weakly_canonical(y, e2);
            return !e1 && !e2 && (px / "").lexically_normal() == (py / "").lexically_normal();
        };
        if (!a.out_dir.empty() && !same_folder(a.out_dir, a.resume_dir))
            throw packlab::UserError(fmt::format("-o {} and --resume {} differ: a resumed run writes into the folder it "
                                                 "resumes (give one of them)", a.out_dir, a.resume_dir));
        std::error_code ec;
        if (!fs::is_directory(a.resume_dir, ec))
            throw packlab::UserError(fmt::format("--resume {}: no such folder", a.resume_dir));
        if (a.scene_path.empty()) {
            if (!a.sets.empty())
                throw packlab::UserError("--resume DIR without a scene continues the run as recorded in DIR; --set "
                                         "cannot change it (give the scene too, or start a new run)");
            packlab::RecordedRun recorded = packlab::recorded_run(a.resume_dir);
            a.scene_path = recorded.scene_path;
            a.sets = std::move(recorded.overrides);
        }
        a.out_dir = a.resume_dir;
    } else {
        if (a.scene_path.empty()) throw packlab::UserError("run: a scene file is required (or --resume DIR)");
        if (a.out_dir.empty()) throw packlab::UserError("run: -o,--output is required: the folder to write into");
    }

    if (resuming && a.force)
        throw packlab::UserError("--resume and --force exclude each other: --resume continues the run in the folder, "
                                 "--force replaces it");
    if (!a.engine.empty()) {
        if (a.threads != 0) throw packlab::UserError("--threads with --engine: give the MPI ranks with --np N");
        g_stop_requested.store(false);
        StopSignals signals;
        return packlab::headless::engine_run_command({a.engine, a.scene_path, a.out_dir, a.sets, a.ranks, a.force},
                                                     plugin_files, g_stop_requested);
    }
    if (a.ranks != 1) throw packlab::UserError("--np is the MPI ranks of --engine lammps; packlab's own engine takes --threads");
    packlab::Registry registry;
    packlab::discover_plugins(plugin_files, registry);
    const packlab::Scene scene = packlab::load_scene(a.scene_path, a.sets, &registry);
    const int n_threads = a.threads != 0 ? a.threads : scene.threads;
    check_thread_count(n_threads, a.threads != 0 ? "--threads" : fmt::format("{}: [scene] threads", a.scene_path));
    // The folder is opened (and locked, for the run and its report) only once the scene is valid.
    const packlab::RunFolder folder(a.out_dir, resuming  ? packlab::FolderMode::resume
                                               : a.force ? packlab::FolderMode::replace
                                                         : packlab::FolderMode::fresh);
    if (n_threads > 0) omp_set_num_threads(n_threads);
    std::cout << fmt::format("threads: {}\n", omp_get_max_threads());
    packlab::SceneRunHooks hooks;
    hooks.log = &std::cout;
    hooks.terminal = isatty(STDERR_FILENO) != 0;
    hooks.progress = make_progress();
    hooks.progress_log = &std::cerr;  // the protocol's per-stage lines, beside the plain job's progress
    packlab::SceneRunOutcome outcome;
    if (scene.protocol_name.empty() && !resuming) {
        // The plain job is short and cannot be resumed: Ctrl-C ends it the default way.
        outcome = packlab::run_scene(scene, registry, a.scene_path, a.sets, folder, resuming, hooks);
    } else {
        g_stop_requested.store(false);
        hooks.stop_requested = &g_stop_requested;
        StopSignals signals;
        outcome = packlab::run_scene(scene, registry, a.scene_path, a.sets, folder, resuming, hooks);
    }
    std::cout.flush();
    if (outcome.already_finished) {
        std::cout << fmt::format("{}: this run is finished (run.json: \"state\": \"finished\"); nothing to resume. Its "
                                 "outputs are in the folder; `packlab run SCENE -o {} --force` would replace them\n",
                                 a.out_dir, a.out_dir);
        return 0;
    }
    if (outcome.interrupted) {
        std::cerr << fmt::format("packlab: stopped before the end; continue with: packlab run --resume {}\n", a.out_dir);
        return 128 + SIGINT;
    }
    if (!outcome.results.empty()) {
        print_results(outcome.results);
        std::cout << "metrics written to " << (fs::path(a.out_dir) / "results.json").string() << "\n";
    }
    // The .vtp is data (with --no-report too); a failure to write it leaves the report to be drawn.
    const int vtk = packlab::headless::write_vtk_output(scene, outcome.packing, a.out_dir);
    if (a.no_report) return vtk;
    const int report = finish_run(scene, registry, outcome.packing, std::move(outcome.results), a.out_dir);
    return vtk != 0 ? vtk : report;
}

// ---- analyze -----------------------------------------------------------------------------------------

int analyze_command(const std::string& packing_path, const std::vector<std::string>& metrics,
                    const std::vector<std::string>& sets, double box, const std::string& out_dir, bool force,
                    const std::vector<std::string>& plugin_files) {
    packlab::Registry registry;
    packlab::discover_plugins(plugin_files, registry);
    const auto requests = packlab::metric_requests(registry, metrics, sets);
    if (requests.empty()) throw packlab::UserError("analyze: no metric plugins are loaded");
    const packlab::Packing packing = packlab::read_packing(packing_path, box);
    // Everything is computed (and checked) before the output folder is touched.
    const auto results = packlab::run_metrics(registry, packing, requests, packing_path);
    const std::string provenance = packlab::results_provenance_json(
        registry, requests,
        fmt::format("\"packing\": {}, \"particles\": {}", packlab::json_string(packing_path), packing.particles.size()));
    packlab::prepare_results_folder(out_dir, force);
    const packlab::FolderLock lock(out_dir);
    const auto files = packlab::write_results(out_dir, results, provenance);
    print_results(results);
    for (const auto& f : files) std::cout << "wrote " << f << "\n";
    return 0;
}

// ---- list, describe --------------------------------------------------------------------------------

int list_command(const std::vector<std::string>& plugin_files) {
    packlab::Registry registry;
    packlab::discover_plugins(plugin_files, registry);
    const auto components = registry.components();
    for (const packlab::ComponentKind kind : {packlab::ComponentKind::protocol, packlab::ComponentKind::metric}) {
        std::vector<const packlab::ComponentInfo*> of_kind;
        std::size_t width = 0;
        for (const auto* c : components)
            if (c->kind == kind) {
                of_kind.push_back(c);
                width = std::max(width, c->name.size());
            }
        std::cout << packlab::to_string(kind) << "s:\n";
        if (of_kind.empty()) std::cout << "  (none)\n";
        for (const auto* c : of_kind)
            std::cout << fmt::format("  {:<{}}  {} {}\n", c->name, width, c->plugin_id, c->plugin_version);
    }
    std::cout << "plugins:\n";
    if (registry.plugins().empty()) std::cout << "  (none)\n";
    for (const auto& p : registry.plugins()) {
        std::cout << fmt::format("  {} {}  {}\n", p.id, p.version, p.file);
        if (!p.summary.empty()) std::cout << fmt::format("    {}\n", p.summary);
    }
    // Broken files found on PACKLAB_PLUGIN_PATH or in the plugin folder: skipped, and why.
    if (!registry.refused().empty()) {
        std::cout << "refused:\n";
        for (const auto& r : registry.refused()) std::cout << fmt::format("  {}\n    {}\n", r.file, r.reason);
    }
    return 0;
}

int describe_command(const std::string& kind_name, const std::string& name,
                     const std::vector<std::string>& plugin_files) {
    if (kind_name == "scene") {
        std::vector<std::string> sections;
        for (const auto& s : packlab::scene_schemas()) {
            if (s.component() == name) {
                std::cout << s.describe();
                return 0;
            }
            sections.push_back(s.component());
        }
        throw packlab::UserError(fmt::format("describe scene: unknown section '{}'; sections: {}", name,
                                             fmt::join(sections, ", ")));
    }
    packlab::ComponentKind kind;
    try {
        kind = packlab::component_kind_from_name(kind_name);
    } catch (const packlab::UserError&) {
        throw packlab::UserError(
            fmt::format("describe: unknown kind '{}'; kinds: protocol, metric, scene", kind_name));
    }
    packlab::Registry registry;
    packlab::discover_plugins(plugin_files, registry);
    const packlab::ComponentInfo* info = nullptr;
    try {
        info = &registry.require(kind, name);
    } catch (const packlab::UserError& e) {
        throw packlab::UserError(fmt::format("describe {}: {}", kind_name, e.what()));
    }
    std::cout << fmt::format("{} {} (plugin {} {}, {})\n", kind_name, info->name, info->plugin_id, info->plugin_version,
                             info->plugin_file);
    std::cout << info->schema.describe();
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    // `render` runs no OpenMP loop: spare it the re-exec.
    if (!(argc > 1 && std::string(argv[1]) == "render")) ensure_passive_wait(argv);
    CLI::App app{"packlab: porous random sphere packings by void expansion, and their degree of heterogeneity"};
    app.require_subcommand(1);
    // The force kernel is part of the version: it is what this binary runs on this CPU.
    app.set_version_flag("--version", [] {
        std::string kernel;
        try {
            kernel = fmt::format("{} (frictionless scenes; friction runs the scalar loop)",
                                 packlab::force_kernel_name(packlab::selected_force_kernel()));
        } catch (const packlab::UserError& e) {
            kernel = fmt::format("none ({})", e.what());
        }
        return fmt::format("packlab {}\nforce kernel: {}", packlab::version(), kernel);
    });
    std::vector<std::string> plugin_files;
    app.add_option("--plugin", plugin_files,
                   "load this plugin (*.packlab.so) before PACKLAB_PLUGIN_PATH and the installed ones (repeatable)");

    RunArgs run_args;
    CLI::App* run = app.add_subcommand("run", "run a scene and write its outputs into a folder");
    run->fallthrough();  // global options (--plugin) after the subcommand too
    run->add_option("scene", run_args.scene_path, "scene file (TOML); optional with --resume");
    run->add_option("-o,--output", run_args.out_dir, "output folder (created if missing)");
    run->add_option("--set", run_args.sets, "override a scene value: KEY=VALUE in TOML syntax, e.g. relax.steps=500 (repeatable)");
    run->add_option("--threads", run_args.threads, "OpenMP threads, 1 to 4 x the cores (0 = the scene's, else all cores)");
    run->add_option("--resume", run_args.resume_dir,
                    "continue the protocol run checkpointed in DIR (its scene and overrides are read from DIR)");
    run->add_flag("--force", run_args.force,
                  "replace the run already in the output folder (removes only the files packlab writes)");
    run->add_option("--engine", run_args.engine,
                    "run the protocol on another engine: lammps (export to DIR/lammps, mpirun -np N lmp, import; "
                    "docs/lammps.md)");
    run->add_option("--np", run_args.ranks, "MPI ranks for --engine (default 1)");
    run->add_flag("--no-report", run_args.no_report,
                  "write the data only: no slice.png, charts or index.html (for sweeps and benchmarks; "
                  "`packlab render` draws them later)");

    CLI::App* list = app.add_subcommand("list", "list the loaded components (by kind) and plugins");
    list->fallthrough();

    std::string analyze_packing, analyze_out;
    std::vector<std::string> analyze_metrics, analyze_sets;
    double analyze_box = 0.0;
    bool analyze_force = false;
    CLI::App* analyze = app.add_subcommand("analyze", "compute DOH metrics of a packing file into a folder");
    analyze->fallthrough();
    analyze->add_option("packing", analyze_packing, "packing file (native, LAMMPS data, extended XYZ, x y z r)")->required();
    analyze->add_option("--metric", analyze_metrics, "a metric to compute (repeatable; default: every loaded metric)");
    analyze->add_option("--set", analyze_sets,
                        "a metric parameter: METRIC.KEY=VALUE in TOML syntax, e.g. pore_size.samples=100000 "
                        "(repeatable; `packlab describe metric NAME` lists them)");
    analyze->add_option("--box", analyze_box, "box edge, in the file's length unit, for plain x y z r files");
    analyze->add_option("-o,--output", analyze_out, "output folder (created if missing)")->required();
    analyze->add_flag("--force", analyze_force,
                      "replace the results already in the output folder (results.json and its series files only)");

    std::string describe_kind, describe_name;
    CLI::App* describe = app.add_subcommand(
        "describe", "print the parameters of a component (protocol, metric) or of a scene section (scene SECTION)");
    describe->fallthrough();
    describe->add_option("kind", describe_kind, "protocol, metric or scene")->required();
    describe->add_option("name", describe_name, "the component's name, or the scene section (e.g. damping)")->required();

    packlab::headless::StudyArgs study_args;
    CLI::App* study = packlab::headless::add_study_command(app, study_args);
    packlab::headless::ExportArgs export_args;
    CLI::App* export_cmd = packlab::headless::add_export_command(app, export_args);
    packlab::headless::ImportArgs import_args;
    CLI::App* import_cmd = packlab::headless::add_import_command(app, import_args);

#ifdef PACKLAB_HAVE_RENDER
    packlab::headless::RenderArgs render_args;
    CLI::App* render = packlab::headless::add_render_command(app, render_args);
    packlab::headless::ConvertArgs convert_args;
    CLI::App* convert = packlab::headless::add_convert_command(app, convert_args);
#endif

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int code = app.exit(e);
        return code == 0 ? 0 : packlab::exit_user_error;
    }
    try {
        if (*run) return run_command(run_args, plugin_files);
        if (*list) return list_command(plugin_files);
        if (*analyze) return analyze_command(analyze_packing, analyze_metrics, analyze_sets, analyze_box, analyze_out, analyze_force, plugin_files);
        if (*describe) return describe_command(describe_kind, describe_name, plugin_files);
        if (*export_cmd) return packlab::headless::export_command(export_args, plugin_files);
        if (*import_cmd) return packlab::headless::import_command(import_args, plugin_files);
        if (*study) {
            g_stop_requested.store(false);
            StopSignals signals;
            return packlab::headless::study_command(study_args, plugin_files, g_stop_requested);
        }
#ifdef PACKLAB_HAVE_RENDER
        if (*convert) return packlab::headless::convert_command(convert_args);
        if (*render) {
            render_args.plugin_files = plugin_files;
            return packlab::headless::render_module().render_command(packlab::headless::render_subcommand(*render),
                                                                     render_args);
        }
#endif
    } catch (const packlab::UserError& e) {
        std::cerr << "packlab: error: " << e.what() << "\n";
        return packlab::exit_user_error;
    } catch (const packlab::NumericalError& e) {
        std::cerr << "packlab: numerical error: " << e.what() << "\n";
        return packlab::exit_numerical_error;
    } catch (const packlab::IoError& e) {
        std::cerr << "packlab: I/O error: " << e.what() << "\n";
        return packlab::exit_io_error;
    } catch (const packlab::PluginError& e) {
        std::cerr << "packlab: plugin error: " << e.what() << "\n";
        return packlab::exit_plugin_error;
    } catch (const std::exception& e) {
        std::cerr << "packlab: internal error: " << e.what() << "\n";
        return 1;
    } catch (...) {
        // The boundaries turn a plugin's odd throws into PluginError; this is the last resort.
        std::cerr << "packlab: internal error: an exception that is not a std::exception\n";
        return 1;
    }
    return 0;
}
