// `packlab export lammps SCENE -o DIR` and `packlab import lammps DIR -o RUN`: a scene's protocol
// run by another engine (LAMMPS under MPI, for sizes beyond one machine), and its output brought
// back as an ordinary run folder. What the deck holds is the protocol's (Protocol::export_to).
#pragma once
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

CLI::App* add_export_command(CLI::App& app, ExportArgs& args);
CLI::App* add_import_command(CLI::App& app, ImportArgs& args);

int export_command(const ExportArgs& args, const std::vector<std::string>& plugin_files);
int import_command(const ImportArgs& args, const std::vector<std::string>& plugin_files);

}  // namespace packlab::headless
