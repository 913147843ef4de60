// `packlab study STUDY.toml -o DIR` and `packlab study --resume DIR`: every run of a study as
// an ordinary run folder under DIR/runs/, as many at once as the cores allow, resumable, then
// the aggregates in DIR/study.json.
#pragma once
#include <atomic>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace packlab::headless {

struct StudyArgs {
    std::string study_path, out_dir, resume_dir;
    int jobs = 0;         // runs at once; 0 = the cores / threads
    int threads = 1;      // OpenMP threads per run
    bool no_report = false;
    bool list_only = false;  // print the runs and exit: the study validated, nothing written
    std::string engine;      // "" = packlab's own; "lammps": each run is `packlab run --engine lammps --np N`
    int ranks = 1;           // MPI ranks per run with --engine
    bool decks_only = false; // with --engine: write each run's deck and the list DIR/decks.txt, run nothing
};

CLI::App* add_study_command(CLI::App& app, StudyArgs& args);

// `stop` is set by Ctrl-C / SIGTERM: the running runs are stopped (they keep their checkpoints)
// and the study exits 130, resumable.
int study_command(const StudyArgs& args, const std::vector<std::string>& plugin_files, const std::atomic<bool>& stop);

}  // namespace packlab::headless
