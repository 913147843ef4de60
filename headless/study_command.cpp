#include "study_command.hpp"

#include <CLI/CLI.hpp>
#include <fcntl.h>
#include <fmt/format.h>
#include <omp.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <thread>

#include "packlab/error.hpp"
#include "packlab/packing.hpp"
#include "packlab/plugin_loader.hpp"
#include "packlab/registry.hpp"
#include "packlab/run_folder.hpp"
#include "packlab/study.hpp"
#include "packlab/study_results.hpp"
#ifdef PACKLAB_HAVE_RENDER
#include "engine_commands.hpp"
#include "render_module.hpp"
#endif

namespace fs = std::filesystem;

namespace packlab::headless {

namespace {

// What a study folder records, so that `--resume DIR` alone continues it.
constexpr const char* study_file = "study.toml";
constexpr const char* base_scene_file = "base_scene.toml";
constexpr const char* reference_file = "reference.toml";  // the study's published values, when it names some
constexpr const char* engine_file = "engine.txt";  // "lammps N" when the runs go through another engine
constexpr const char* decks_file = "decks.txt";    // --decks-only: one deck folder per line, for a job array

// One run of the study in a child process: `packlab run ...` with its output in its log.
struct Child {
    pid_t pid = -1;
    std::size_t run = 0;
    std::chrono::steady_clock::time_point started;
};

pid_t spawn(const std::vector<std::string>& args, const fs::path& log) {
    const pid_t parent = ::getpid();
    const pid_t pid = ::fork();
    if (pid < 0) throw IoError(fmt::format("cannot start a run: fork: {}", std::strerror(errno)));
    if (pid > 0) return pid;
    // The child: a stop request when the study dies (even by SIGKILL), so that no run goes on
    // writing a folder nobody watches.
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(130);
    // Its own process group: a Ctrl-C at the terminal reaches the study alone, which passes one
    // stop request on. Reached by both, a run would take the second signal as "kill now".
    ::setpgid(0, 0);
    const int in = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (in < 0 || fd < 0 || ::dup2(in, 0) < 0 || ::dup2(fd, 1) < 0 || ::dup2(fd, 2) < 0) ::_exit(4);
    std::vector<char*> argv;
    std::vector<std::string> copy = args;
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv("/proc/self/exe", argv.data());
    ::_exit(127);
}

std::string last_line(const fs::path& log) {
    std::istringstream in(read_text_file(log));
    std::string line, last;
    while (std::getline(in, line))
        if (!line.empty()) last = line;
    return last;
}

// The command as typed, for the report's provenance.
std::string command_line(const StudyArgs& a) {
    std::string c = "packlab study";
    if (!a.resume_dir.empty()) c += " --resume " + a.resume_dir;
    else c += fmt::format(" {} -o {}", a.study_path, a.out_dir);
    if (a.jobs != 0) c += fmt::format(" --jobs {}", a.jobs);
    if (a.threads != 1) c += fmt::format(" --threads {}", a.threads);
    if (!a.engine.empty()) c += fmt::format(" --engine {} --np {}", a.engine, a.ranks);
    if (a.decks_only) c += " --decks-only";
    if (a.no_report) c += " --no-report";
    return c;
}

std::string duration(double s) {
    if (s < 90) return fmt::format("{:.0f} s", s);
    if (s < 5400) return fmt::format("{:.0f} min", s / 60);
    return fmt::format("{:.1f} h", s / 3600);
}

}  // namespace

CLI::App* add_study_command(CLI::App& app, StudyArgs& args) {
    CLI::App* study = app.add_subcommand("study", "run a study (a scene over swept values and seeds) into a folder");
    study->fallthrough();
    study->add_option("study", args.study_path, "study file (TOML); not with --resume");
    study->add_option("-o,--output", args.out_dir, "output folder (created if missing)");
    study->add_option("--resume", args.resume_dir, "continue the study in DIR (finished runs are not run again)");
    study->add_option("--jobs", args.jobs, "runs at once (0 = the cores / --threads)");
    study->add_option("--threads", args.threads, "OpenMP threads per run (default 1: on 2 cores, 2 runs of 1 thread "
                                                 "beat 1 run of 2)");
    study->add_flag("--no-report", args.no_report, "no report per run (the data only)");
    study->add_option("--engine", args.engine, "run each point on another engine: lammps (`packlab run --engine lammps "
                                               "--np N`; docs/lammps.md); a resume keeps the study's engine");
    study->add_option("--np", args.ranks, "MPI ranks per run with --engine (default 1; --jobs defaults to the cores / N)");
    study->add_flag("--decks-only", args.decks_only, "with --engine: write every run's deck and DIR/decks.txt for a "
                                                     "cluster's job array, run nothing; --resume DIR imports them");
    study->add_flag("--list", args.list_only, "validate the study and list its runs; run nothing, write nothing");
    return study;
}

int study_command(const StudyArgs& a, const std::vector<std::string>& plugin_files, const std::atomic<bool>& stop) {
    const bool resuming = !a.resume_dir.empty();
    if (resuming && !a.study_path.empty())
        throw UserError("study: give a study file with -o DIR, or --resume DIR alone (it continues the study "
                        "recorded there)");
    if (!resuming && (a.study_path.empty() || (a.out_dir.empty() && !a.list_only)))
        throw UserError("study: a study file and -o DIR are required (or --resume DIR)");
    if (resuming && !a.out_dir.empty() && fs::path(a.out_dir).lexically_normal() != fs::path(a.resume_dir).lexically_normal())
        throw UserError(fmt::format("study: -o {} and --resume {} differ: a resumed study writes into its folder",
                                    a.out_dir, a.resume_dir));
    const int cores = std::max(omp_get_num_procs(), 1);
    if (a.threads < 1 || a.threads > 4 * cores)
        throw UserError(fmt::format("study --threads = {}: allowed 1 to {} (4 x the {} cores)", a.threads, 4 * cores, cores));
    if (a.jobs < 0 || a.jobs > 64)
        throw UserError(fmt::format("study --jobs = {}: allowed 1 to 64, or 0 for the cores / --threads", a.jobs));
    const fs::path dir = resuming ? a.resume_dir : a.out_dir;
    // The engine: as given, or as the study recorded it (a resume must not switch engines).
    std::string engine = a.engine;
    int ranks = a.ranks;
    {
        std::error_code e;
        const fs::path recorded = dir / engine_file;
        if (resuming && fs::is_regular_file(recorded, e)) {
            std::istringstream in(read_text_file(recorded.string()));
            std::string rec_engine;
            int rec_ranks = 1;
            in >> rec_engine >> rec_ranks;
            if (!engine.empty() && engine != rec_engine)
                throw UserError(fmt::format("study --resume {}: its runs go through --engine {}; a resume cannot switch "
                                            "to --engine {}", dir.string(), rec_engine, engine));
            engine = rec_engine;
            if (a.ranks == 1) ranks = rec_ranks;
        } else if (resuming && !engine.empty()) {
            throw UserError(fmt::format("study --resume {}: its runs use packlab's own engine; a resume cannot switch to "
                                        "--engine {}", dir.string(), engine));
        }
    }
    if (!engine.empty() && engine != "lammps")
        throw UserError(fmt::format("study --engine {}: unknown engine; known: lammps", engine));
    if (ranks < 1 || ranks > 4096) throw UserError(fmt::format("study --np = {}: allowed 1 to 4096", ranks));
    if (engine.empty() && (a.ranks != 1 || a.decks_only))
        throw UserError("study: --np and --decks-only go with --engine lammps");
    if (!engine.empty() && a.threads != 1)
        throw UserError("study: --threads is packlab's engine's; with --engine give the MPI ranks per run with --np");
    const int jobs = a.jobs > 0 ? a.jobs : std::max(1, cores / (engine.empty() ? a.threads : ranks));

    Registry registry;
    discover_plugins(plugin_files, registry);
    std::error_code ec;
    Study study;
    if (resuming) {
        if (!fs::is_regular_file(dir / study_file, ec))
            throw UserError(fmt::format("--resume {}: not a study folder (no {})", dir.string(), study_file));
        study = load_study((dir / study_file).string(), &registry, (dir / base_scene_file).string(),
                           fs::is_regular_file(dir / reference_file, ec) ? (dir / reference_file).string() : "");
    } else {
        // Everything is validated before the folder is touched.
        study = load_study(a.study_path, &registry);
        if (a.list_only) {
            const auto runs = study.runs();
            std::cout << fmt::format("study {}: {} points x {} seeds = {} runs of {}\n", study.name, study.points.size(),
                                     study.seeds.size(), runs.size(), study.scene_path);
            for (const auto& r : runs) std::cout << fmt::format("  {}  --set {}\n", r.folder, fmt::join(r.overrides, " --set "));
            return 0;
        }
        if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
            throw UserError(fmt::format("{}: is a file, not a folder; give a folder for the study", dir.string()));
        if (fs::is_regular_file(dir / study_file, ec))
            throw UserError(fmt::format("{}: holds a study already; continue it with `packlab study --resume {}`, or "
                                        "write to another folder", dir.string(), dir.string()));
        fs::create_directories(dir, ec);
        if (ec) throw IoError(fmt::format("{}: cannot create the study folder: {}", dir.string(), ec.message()));
    }
    const FolderLock lock(dir.string());
    if (!resuming) {
        write_file_atomically((dir / base_scene_file).string(), read_text_file(study.scene_path));
        write_file_atomically((dir / study_file).string(), read_text_file(a.study_path));
        study.scene_path = (dir / base_scene_file).string();
        if (!study.reference.path.empty()) {
            write_file_atomically((dir / reference_file).string(), read_text_file(study.reference.path));
            study.reference.path = (dir / reference_file).string();
        }
    }
    if (!resuming && !engine.empty())
        write_file_atomically((dir / engine_file).string(), fmt::format("{} {}\n", engine, ranks));
    fs::create_directories(dir / "runs", ec);
    fs::create_directories(dir / "logs", ec);
    if (ec) throw IoError(fmt::format("{}: cannot create runs/ and logs/: {}", dir.string(), ec.message()));

    // What each run needs: nothing (finished), a resume (it holds a run), or a fresh start.
    const std::vector<StudyRun> runs = study.runs();
    std::vector<std::size_t> todo;
    std::size_t done = 0;
    for (std::size_t k = 0; k < runs.size(); ++k) {
        if (inspect_folder((dir / runs[k].folder).string()).state == "finished") ++done;
        else todo.push_back(k);
    }
    const std::string each = engine.empty()
                                 ? fmt::format("{} thread{}", a.threads, a.threads == 1 ? "" : "s")
                                 : fmt::format("{} {} MPI rank{}", engine, ranks, ranks == 1 ? "" : "s");
    std::cout << fmt::format("study {}: {} points x {} seeds = {} runs; {} finished before, {} to run, {} at once "
                             "with {} each\n",
                             study.name, study.points.size(), study.seeds.size(), runs.size(), done, todo.size(), jobs,
                             each)
              << std::flush;

    if (a.decks_only) {
        // For a cluster: every unfinished run's deck where `packlab run --engine` looks for it, and
        // their list for a job array (docs/lammps.md); a later --resume imports the finished ones.
        std::string list;
        for (const std::size_t k : todo) {
            const fs::path deck = fs::absolute(dir / runs[k].folder / deck_folder).lexically_normal();
            if (!deck_finished(deck.string(), study.scene_path, runs[k].overrides)) {
                fs::create_directories(deck.parent_path(), ec);
                write_deck({engine, study.scene_path, deck.string(), runs[k].overrides, true}, plugin_files);
            }
            list += deck.string() + "\n";
        }
        write_file_atomically((dir / decks_file).string(), list);
        std::cout << fmt::format("study {}: {} decks listed in {}; run each with `cd DECK && mpirun -np {} lmp -in "
                                 "in.vem` (a Slurm array: docs/lammps.md), then: packlab study --resume {}\n",
                                 study.name, todo.size(), (dir / decks_file).string(), ranks, dir.string());
        return 0;
    }

    std::vector<std::string> common;
    for (const auto& p : plugin_files) common.insert(common.end(), {"--plugin", p});
    if (engine.empty()) common.insert(common.end(), {"--threads", std::to_string(a.threads)});
    else common.insert(common.end(), {"--engine", engine, "--np", std::to_string(ranks), "--force"});
    if (a.no_report) common.push_back("--no-report");

    const bool terminal = isatty(STDERR_FILENO) != 0;
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<Child> running;
    std::vector<std::pair<std::size_t, int>> failed;  // run, exit code
    std::size_t next = 0, finished_now = 0;
    double finished_wall = 0;
    auto progress = [&] {
        const std::size_t left = todo.size() - next;
        const double per_run = finished_now > 0 ? finished_wall / static_cast<double>(finished_now) : 0;
        const double eta = per_run * static_cast<double>(left + running.size()) / static_cast<double>(jobs);
        const std::string line =
            fmt::format("study {}: {} done, {} running, {} left{}{}", study.name, done, running.size(), left,
                        failed.empty() ? "" : fmt::format(", {} failed", failed.size()),
                        finished_now > 0 ? fmt::format("; ETA ~{}", duration(eta)) : std::string());
        if (terminal) std::cerr << "\r\033[K" << line << std::flush;
        else std::cerr << line << "\n";
    };
    bool stopped = false;
    auto last_progress = t0;
    progress();
    while (next < todo.size() || !running.empty()) {
        if (stop.load() && !stopped) {
            stopped = true;
            // The runs are in their own process groups: this is their one stop request.
            for (const auto& c : running) ::kill(c.pid, SIGINT);
        }
        while (!stopped && running.size() < static_cast<std::size_t>(jobs) && next < todo.size()) {
            const StudyRun& run = runs[todo[next]];
            const fs::path folder = dir / run.folder;
            std::vector<std::string> args = {"packlab", "run"};
            if (engine.empty() && inspect_folder(folder.string()).holds_run()) {
                args.insert(args.end(), {"--resume", folder.string()});
            } else {
                args.push_back(study.scene_path);
                for (const auto& o : run.overrides) args.insert(args.end(), {"--set", o});
                args.insert(args.end(), {"-o", folder.string()});
            }
            args.insert(args.end(), common.begin(), common.end());
            const fs::path log = dir / "logs" / (fs::path(run.folder).filename().string() + ".log");
            running.push_back({spawn(args, log), todo[next], std::chrono::steady_clock::now()});
            ++next;
        }
        if (stopped && next < todo.size()) next = todo.size();  // start nothing more
        int status = 0;
        const pid_t pid = ::waitpid(-1, &status, WNOHANG);
        if (pid > 0) {
            const auto it = std::find_if(running.begin(), running.end(), [&](const Child& c) { return c.pid == pid; });
            if (it != running.end()) {
                const StudyRun& run = runs[it->run];
                const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
                const fs::path log = dir / "logs" / (fs::path(run.folder).filename().string() + ".log");
                if (code == 0) {
                    ++done;
                    ++finished_now;
                    finished_wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - it->started).count();
                } else if (!(stopped && code == 130)) {
                    failed.emplace_back(it->run, code);
                    if (terminal) std::cerr << "\n";
                    std::cerr << fmt::format("study {}: run {} failed (exit {}): {} (log: {})\n", study.name, run.folder,
                                             code, last_line(log), log.string());
                }
                running.erase(it);
                progress();
                last_progress = std::chrono::steady_clock::now();
            }
            continue;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        if (std::chrono::steady_clock::now() - last_progress > std::chrono::seconds(terminal ? 1 : 30)) {
            progress();
            last_progress = std::chrono::steady_clock::now();
        }
    }
    if (terminal) std::cerr << "\n";

    // The aggregates over whatever has finished, also after a stop (n says how many).
    const auto summaries = summarise_study(study, dir.string());
    std::vector<std::string> problems;
    const std::string fits = study_fits_json(study, summaries, &problems);
    write_file_atomically((dir / "study.json").string(), study_json(study, summaries, fits));
    for (const auto& t : study.tables) {
        write_file_atomically((dir / (t.name + ".csv")).string(), study_table_csv(study, summaries, t));
        std::cout << fmt::format("study {}: table {}\n", study.name, (dir / (t.name + ".csv")).string());
    }
    std::cout << fmt::format("study {}: {} of {} runs finished; aggregates in {}\n", study.name, done, runs.size(),
                             (dir / "study.json").string());
    for (const auto& s : summaries)
        std::cout << fmt::format("  {:<40} n = {}\n", study.points[s.point].label, s.runs.size());
    for (const auto& p : problems) std::cout << "  warning: " << p << "\n";
#ifdef PACKLAB_HAVE_RENDER
    // The figures and the report over what has finished, after a stop too (a few seconds): the
    // report then marks the runs left, so a stopped study can be looked at before it is resumed.
    {
        const RenderModule& drawing = render_module();
        StudyReportInput report{&study, &summaries, fits,
                                drawing.write_study_figures(study, summaries, fits, dir.string(), std::cout),
                                dir.string(), command_line(a)};
        std::cout << fmt::format("study {}: report {}\n", study.name, drawing.write_study_report(report));
    }
#endif
    if (stopped) {
        std::cerr << fmt::format("packlab: study stopped; continue with: packlab study --resume {}\n", dir.string());
        return 130;
    }
    if (!failed.empty()) {
        std::cerr << fmt::format("packlab: {} of the study's runs failed; the others are aggregated. Fix the cause (see "
                                 "the logs) and continue with: packlab study --resume {}\n",
                                 failed.size(), dir.string());
        return failed.front().second == 130 ? 1 : failed.front().second;
    }
    return 0;
}

}  // namespace packlab::headless
