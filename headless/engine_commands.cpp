#include "engine_commands.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "packlab/error.hpp"
#include "packlab/packing.hpp"
#include "packlab/plugin_loader.hpp"
#include "packlab/registry.hpp"
#include "packlab/run_folder.hpp"
#include "packlab/scene.hpp"
#include "packlab/scene_run.hpp"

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

int export_command(const ExportArgs& a, const std::vector<std::string>& plugin_files) {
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
    export_scene(scene, registry, a.scene_path, a.engine, a.out_dir, std::cout);
    // The scene as given and its overrides, so that `packlab import` rebuilds the same scene.
    std::string overrides;
    for (const auto& s : a.sets) overrides += s + "\n";
    write_file_atomically((dir / resume_scene_file).string(), read_text_file(a.scene_path));
    write_file_atomically((dir / resume_overrides_file).string(), overrides);
    std::cout << fmt::format("run it with:  cd {} && mpirun -np 2 lmp -in in.vem\nthen:         packlab import {} {} "
                             "-o RUN\n", a.out_dir, a.engine, a.out_dir);
    return 0;
}

int import_command(const ImportArgs& a, const std::vector<std::string>& plugin_files) {
    require_known_engine(a.engine, "import");
    const fs::path from(a.from);
    std::error_code ec;
    if (!fs::is_regular_file(from / resume_scene_file, ec))
        throw UserError(fmt::format("import: {} is not a folder `packlab export` wrote (no {})", a.from,
                                    resume_scene_file));
    std::vector<std::string> sets;
    std::istringstream lines(fs::exists(from / resume_overrides_file, ec) ? read_text_file(from / resume_overrides_file) : "");
    for (std::string line; std::getline(lines, line);)
        if (!line.empty()) sets.push_back(line);
    Registry registry;
    discover_plugins(plugin_files, registry);
    const std::string scene_path = (from / resume_scene_file).string();
    const Scene scene = load_scene(scene_path, sets, &registry);
    const RunFolder folder(a.out_dir, a.force ? FolderMode::replace : FolderMode::fresh);
    SceneRunHooks hooks;
    hooks.log = &std::cout;
    const SceneRunOutcome outcome = import_scene(scene, registry, scene_path, sets, a.engine, a.from, folder, hooks);
    for (const auto& r : outcome.results)
        for (const auto& s : r.scalars)
            std::cout << fmt::format("  {}.{} = {}\n", r.metric, s.name, s.value);
    std::cout << fmt::format("run folder: {} (packlab render draws its report)\n", a.out_dir);
    return 0;
}

}  // namespace packlab::headless
