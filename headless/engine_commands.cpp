#include "engine_commands.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <thread>

#include "packlab/error.hpp"
#include "packlab/packing.hpp"
#include "packlab/plugin_loader.hpp"
#include "packlab/registry.hpp"
#include "packlab/run_folder.hpp"
#include "packlab/scene.hpp"
#include "packlab/scene_run.hpp"
#include "vtk_output.hpp"

namespace fs = std::filesystem;

namespace packlab::headless {

namespace {

// The engines a protocol may export to; each protocol says which of them it can express.
void require_known_engine(const std::string& engine, const char* command) {
    if (engine != "lammps")
        throw UserError(fmt::format("{}: unknown engine '{}'; known: lammps", command, printable_excerpt(engine)));
}

}  // namespace

CLI::App* add_export_command(CLI::App& app, ExportArgs& args) {
    CLI::App* c = app.add_subcommand("export", "write a scene's protocol as another engine's input (lammps: in.vem "
                                                "and start.data, for mpirun -np N lmp -in in.vem)");
    c->fallthrough();
    c->add_option("engine", args.engine, "the engine: lammps")->required();
    c->add_option("scene", args.scene_path, "scene file (TOML)")->required();
    c->add_option("-o,--output", args.out_dir, "folder for the deck (created if missing)")->required();
    c->add_option("--set", args.sets, "override a scene value: KEY=VALUE in TOML syntax (repeatable)");
    c->add_flag("--force", args.force, "replace a deck already in the folder");
    return c;
}

CLI::App* add_import_command(CLI::App& app, ImportArgs& args) {
    CLI::App* c = app.add_subcommand("import", "turn another engine's run of an exported deck into a run folder "
                                                "(packing, run.json, history, the scene's metrics)");
    c->fallthrough();
    c->add_option("engine", args.engine, "the engine: lammps")->required();
    c->add_option("from", args.from, "the folder `packlab export` wrote and the engine ran in")->required();
    c->add_option("-o,--output", args.out_dir, "the run folder to write (created if missing)")->required();
    c->add_flag("--force", args.force, "replace the run already in the output folder");
    return c;
}

namespace {

// What LAMMPS writes when it runs a deck: a replaced deck must not keep the old run's, or that
// run would pass for the new deck's (deck_finished).
constexpr const char* engine_outputs[] = {"final.data", "log.lammps", "vem_history.csv", "lmp.out"};

}  // namespace

void write_deck(const ExportArgs& a, const std::vector<std::string>& plugin_files) {
    require_known_engine(a.engine, "export");
    Registry registry;
    discover_plugins(plugin_files, registry);
    const Scene scene = load_scene(a.scene_path, a.sets, &registry);
    std::error_code ec;
    const fs::path dir(a.out_dir);
    if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
        throw UserError(fmt::format("export: {} is a file; give a folder for the deck", a.out_dir));
    if (!a.force)
        for (const char* f : {"in.vem", resume_scene_file})
            if (fs::exists(dir / f, ec))
                throw UserError(fmt::format("export: {} holds an exported deck already ({}); write to another folder "
                                            "or give --force", a.out_dir, f));
    for (const char* f : engine_outputs) fs::remove(dir / f, ec);
    export_scene(scene, registry, a.scene_path, a.engine, a.out_dir, std::cout);
    // The scene as given and its overrides, so that `packlab import` rebuilds the same scene.
    record_run(a.out_dir, a.scene_path, a.sets);
}

namespace {

// `mpirun -np N lmp -in in.vem` in `deck`, its output in deck/lmp.out; in its own process group,
// so that a stop ends mpirun and its ranks together. Returns the exit code, or 130 when stopped.
int run_mpirun(const fs::path& deck, int ranks, const std::atomic<bool>& stop) {
    const fs::path out = deck / "lmp.out";
    const pid_t pid = ::fork();
    if (pid < 0) throw IoError(fmt::format("cannot start mpirun: fork: {}", std::strerror(errno)));
    if (pid == 0) {
        ::setpgid(0, 0);
        const int in = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
        const int fd = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
        if (::chdir(deck.c_str()) != 0 || in < 0 || fd < 0 || ::dup2(in, 0) < 0 || ::dup2(fd, 1) < 0 || ::dup2(fd, 2) < 0)
            ::_exit(126);
        const std::string np = std::to_string(ranks);
        ::execlp("mpirun", "mpirun", "-np", np.c_str(), "lmp", "-in", "in.vem", static_cast<char*>(nullptr));
        ::_exit(127);
    }
    ::setpgid(pid, pid);
    for (;;) {
        int status = 0;
        const pid_t done = ::waitpid(pid, &status, WNOHANG);
        if (done == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        if (stop.load()) {
            ::kill(-pid, SIGTERM);
            ::waitpid(pid, &status, 0);
            return 130;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
}

std::string last_words_of(const fs::path& file) {
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) return {};
    std::istringstream in(read_text_file(file.string()));
    std::string line, last;
    // Open MPI frames its messages in lines of dashes: the last line that says something.
    while (std::getline(in, line))
        if (line.find_first_not_of("- \t") != std::string::npos) last = line;
    return last;
}

}  // namespace

int export_command(const ExportArgs& a, const std::vector<std::string>& plugin_files) {
    write_deck(a, plugin_files);
    std::cout << fmt::format("run it with:  cd {} && mpirun -np 2 lmp -in in.vem\nthen:         packlab import {} {} "
                             "-o RUN\n", a.out_dir, a.engine, a.out_dir);
    return 0;
}

bool deck_finished(const std::string& deck, const std::string& scene_path, const std::vector<std::string>& sets) {
    const fs::path d(deck);
    std::error_code ec;
    for (const char* f : {resume_scene_file, "final.data", "log.lammps"})
        if (!fs::is_regular_file(d / f, ec)) return false;
    const RecordedRun recorded = recorded_run(deck);
    return read_text_file(recorded.scene_path) == read_text_file(scene_path) && recorded.overrides == sets &&
           read_text_file((d / "log.lammps").string()).find("Total wall time: ") != std::string::npos;
}

int engine_run_command(const EngineRunArgs& a, const std::vector<std::string>& plugin_files,
                       const std::atomic<bool>& stop) {
    require_known_engine(a.engine, "run --engine");
    if (a.ranks < 1 || a.ranks > 4096)
        throw UserError(fmt::format("run --np = {}: allowed 1 to 4096 MPI ranks", a.ranks));
    {
        // Validated before anything is written.
        Registry registry;
        discover_plugins(plugin_files, registry);
        load_scene(a.scene_path, a.sets, &registry);
    }
    const FolderContents found = inspect_folder(a.out_dir);
    if (!a.force && found.holds_run())
        throw UserError(fmt::format("{}: holds {}; write to another folder, or add --force to replace it (removes only "
                                    "packlab's files)", a.out_dir, found.describe()));
    const fs::path deck = fs::path(a.out_dir) / deck_folder;
    std::error_code ec;
    fs::create_directories(a.out_dir, ec);
    if (ec) throw IoError(fmt::format("{}: cannot create the run folder: {}", a.out_dir, ec.message()));
    std::optional<FolderLock> lock(std::in_place, a.out_dir);  // no second run of this folder meanwhile
    if (deck_finished(deck.string(), a.scene_path, a.sets)) {
        std::cout << fmt::format("{}: LAMMPS finished this deck already (for the same scene and overrides): importing "
                                 "it without running it again\n", deck.string());
    } else {
        write_deck({a.engine, a.scene_path, deck.string(), a.sets, true}, plugin_files);
        std::cout << fmt::format("running: cd {} && mpirun -np {} lmp -in in.vem  (output in {})\n", deck.string(),
                                 a.ranks, (deck / "lmp.out").string())
                  << std::flush;
        const auto t0 = std::chrono::steady_clock::now();
        const int code = run_mpirun(deck, a.ranks, stop);
        if (code == 130) {
            std::cerr << fmt::format("packlab: stopped: LAMMPS was ended; the deck has no checkpoint, so the same command "
                                     "runs it again from the start\n");
            return 130;
        }
        if (code != 0)
            throw IoError(fmt::format("mpirun -np {} lmp -in in.vem in {} failed (exit {}){}: {}", a.ranks, deck.string(),
                                      code,
                                      code == 127 ? ": mpirun not found (install openmpi-bin and lammps: "
                                                    "scripts/install-deps.sh)"
                                                  : "",
                                      last_words_of(deck / "lmp.out")));
        std::cout << fmt::format("LAMMPS finished in {:.0f} s\n",
                                 std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    lock.reset();  // the import takes the folder's lock itself
    return import_command({a.engine, deck.string(), a.out_dir, true}, plugin_files);
}

int import_command(const ImportArgs& a, const std::vector<std::string>& plugin_files) {
    require_known_engine(a.engine, "import");
    const fs::path from(a.from);
    std::error_code ec;
    if (!fs::is_regular_file(from / resume_scene_file, ec))
        throw UserError(fmt::format("import: {} is not a folder `packlab export` wrote (no {})", a.from,
                                    resume_scene_file));
    const RecordedRun recorded = recorded_run(a.from);
    const std::vector<std::string>& sets = recorded.overrides;
    const std::string& scene_path = recorded.scene_path;
    Registry registry;
    discover_plugins(plugin_files, registry);
    const Scene scene = load_scene(scene_path, sets, &registry);
    const RunFolder folder(a.out_dir, a.force ? FolderMode::replace : FolderMode::fresh);
    SceneRunHooks hooks;
    hooks.log = &std::cout;
    const SceneRunOutcome outcome = import_scene(scene, registry, scene_path, sets, a.engine, a.from, folder, hooks);
    for (const auto& r : outcome.results)
        for (const auto& s : r.scalars)
            std::cout << fmt::format("  {}.{} = {}\n", r.metric, s.name, s.value);
    const int vtk = write_vtk_output(scene, outcome.packing, a.out_dir);
    std::cout << fmt::format("run folder: {} (packlab render draws its report)\n", a.out_dir);
    return vtk;
}

}  // namespace packlab::headless
