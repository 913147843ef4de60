// `packlab export lammps SCENE -o DIR` and `packlab import lammps DIR -o RUN`: a scene's protocol
// run by another engine (LAMMPS under MPI, for sizes beyond one machine), and its output brought
// back as an ordinary run folder. What the deck holds is the protocol's (Protocol::export_to).
#pragma once
#include <atomic>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace packlab::headless {

struct ExportArgs {
    std::string engine, scene_path, out_dir;
    std::vector<std::string> sets;
    bool force = false;
};

struct ImportArgs {
    std::string engine, from, out_dir;
    bool force = false;
};

// `packlab run SCENE -o DIR --engine lammps --np N`: the three steps in one command. The deck
// goes to DIR/lammps (deck_folder), `mpirun -np N lmp -in in.vem` runs there (its output in
// DIR/lammps/lmp.out), and the result is imported into DIR. A deck in DIR/lammps that LAMMPS
// finished for the same scene and overrides (run elsewhere, e.g. on a cluster) is imported
// without running it again. `stop` (Ctrl-C) ends mpirun; the command then exits 130.
struct EngineRunArgs {
    std::string engine, scene_path, out_dir;
    std::vector<std::string> sets;
    int ranks = 1;
    bool force = false;  // replace a run already in DIR
};
inline constexpr const char* deck_folder = "lammps";

int engine_run_command(const EngineRunArgs& args, const std::vector<std::string>& plugin_files,
                       const std::atomic<bool>& stop);

// Whether `deck` holds a deck that LAMMPS finished for this scene file and these overrides.
bool deck_finished(const std::string& deck, const std::string& scene_path, const std::vector<std::string>& sets);

// The deck in args.out_dir and the scene and overrides it was written from (for `packlab import`
// and deck_finished): what `packlab export` writes, without its hint.
void write_deck(const ExportArgs& args, const std::vector<std::string>& plugin_files);

CLI::App* add_export_command(CLI::App& app, ExportArgs& args);
CLI::App* add_import_command(CLI::App& app, ImportArgs& args);

int export_command(const ExportArgs& args, const std::vector<std::string>& plugin_files);
int import_command(const ImportArgs& args, const std::vector<std::string>& plugin_files);

}  // namespace packlab::headless
