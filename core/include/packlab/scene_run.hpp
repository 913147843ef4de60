// Running a validated scene into a folder: the one path shared by `packlab run` and packlab-gui.
#pragma once
#include <atomic>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include "packlab/metric.hpp"
#include "packlab/packing.hpp"
#include "packlab/protocol.hpp"
#include "packlab/registry.hpp"
#include "packlab/run_folder.hpp"
#include "packlab/scene.hpp"
#include "packlab/simulation.hpp"

namespace packlab {

// The files in a protocol run's folder that let `packlab run --resume DIR` continue it: the scene
// as given (a byte copy) and the --set overrides, one per line.
inline constexpr const char* resume_scene_file = "scene.toml";
inline constexpr const char* resume_overrides_file = "overrides.txt";

// What `packlab run --resume DIR` continues, as recorded in DIR: the scene (DIR/scene.toml) and
// the run's --set overrides (DIR/overrides.txt, one per line). The CLI and the GUI's Resume both
// start from it. UserError when DIR is missing or holds no recorded scene.
struct RecordedRun {
    std::string scene_path;
    std::vector<std::string> overrides;
};
RecordedRun recorded_run(const std::string& dir);
// Records in `dir` what recorded_run reads back: a byte copy of the scene file and the overrides,
// one per line. A fresh protocol run and an exported deck both record themselves this way.
void record_run(const std::string& dir, const std::string& scene_path, const std::vector<std::string>& overrides);

struct SceneRunHooks {
    std::ostream* log = nullptr;                         // the run log (required)
    bool terminal = false;                               // stderr is a terminal (progress redraws a line)
    const std::atomic<bool>* stop_requested = nullptr;   // stop soon: protocols at once, the plain job at its next progress line
    ProgressFn progress;                                 // the plain job's progress (may be empty)
    std::function<void(const std::string& what)> on_stage;            // protocols: after each stage
    std::function<void(const StageSnapshot& snapshot)> on_snapshot;   // protocols: the state after each stage
    std::ostream* progress_log = nullptr;  // protocols' per-stage progress lines (ProtocolContext::progress_log)
};

struct SceneRunOutcome {
    bool interrupted = false;       // stopped on request: no final packing, or no metrics yet
    bool already_finished = false;  // --resume of a finished run: nothing was done
    Packing packing;                // the final packing (SI)
    std::vector<Result> results;    // the scene's [[metric]]s on it, also written to out_dir/results.json
    // interrupted: what the folder keeps to resume from, as the protocol said (ProtocolContext::kept,
    // also run.json's "kept"), e.g. "cycle 4"; "the packing" when it stopped during the metrics;
    // empty when the protocol does not say.
    std::string kept;
};

// What defines a run, for the resume checks: the normalised scene without its provenance comment
// (the scene's path differs between a run and its resume, and a moved folder is the same run)
// and the id and version of the plugin of each component the scene uses.
std::string run_identity(const Scene& scene, const Registry* registry);

// Runs `scene` (as loaded from `scene_path` with `overrides`) into the opened run folder: its
// [protocol], or the plain job; then the scene's [[metric]]s into results.json and CSVs, checking
// for a stop between metrics. The folder's run.json records the state as it goes: running,
// stopped (with the stage: protocol or metrics), finished, failed (with the error). A fresh
// protocol run first records scene.toml and overrides.txt (for --resume) and removes them again,
// with the folder's other traces, when the protocol refuses its parameters. Resuming a folder
// whose protocol finished (stopped during the metrics) computes only the metrics, from the
// packing the run wrote; resuming a finished run does nothing (outcome.already_finished).
// Throws UserError / NumericalError / IoError.
SceneRunOutcome run_scene(const Scene& scene, const Registry& registry, const std::string& scene_path,
                          const std::vector<std::string>& overrides, const RunFolder& folder, bool resume,
                          const SceneRunHooks& hooks);

// As run_scene on a fresh folder, but the protocol's stages were run by another engine: `from`
// is the folder `packlab export ENGINE` wrote and that engine ran; Protocol::import_from reads it
// into the run folder (packing, run.json, history), then the scene's [[metric]]s run as usual.
SceneRunOutcome import_scene(const Scene& scene, const Registry& registry, const std::string& scene_path,
                             const std::vector<std::string>& overrides, const std::string& engine,
                             const std::string& from, const RunFolder& folder, const SceneRunHooks& hooks);

// Writes the scene's protocol as input for another engine (Protocol::export_to) into `out_dir`,
// through the same plugin boundary as a run (a plugin's own exception names the plugin).
// UserError when the scene has no [protocol] or the protocol cannot express it for `engine`.
void export_scene(const Scene& scene, const Registry& registry, const std::string& scene_path,
                  const std::string& engine, const std::string& out_dir, std::ostream& log);

// As above, opening (and locking) `out_dir` in `mode` for the run's duration.
SceneRunOutcome run_scene(const Scene& scene, const Registry& registry, const std::string& scene_path,
                          const std::vector<std::string>& overrides, const std::string& out_dir, FolderMode mode,
                          const SceneRunHooks& hooks);

}  // namespace packlab
