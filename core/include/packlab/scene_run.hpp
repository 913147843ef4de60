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
#include "packlab/scene.hpp"
#include "packlab/simulation.hpp"

namespace packlab {

// The files in a protocol run's folder that let `packlab run --resume DIR` continue it: the scene
// as given (a byte copy) and the --set overrides, one per line.
inline constexpr const char* resume_scene_file = "scene.toml";
inline constexpr const char* resume_overrides_file = "overrides.txt";

struct SceneRunHooks {
    std::ostream* log = nullptr;                         // the run log (required)
    bool terminal = false;                               // stderr is a terminal (progress redraws a line)
    const std::atomic<bool>* stop_requested = nullptr;   // stop soon: protocols at once, the plain job at its next progress line
    ProgressFn progress;                                 // the plain job's progress (may be empty)
    std::function<void(const std::string& what)> on_stage;            // protocols: after each stage
    std::function<void(const StageSnapshot& snapshot)> on_snapshot;   // protocols: the state after each stage
};

struct SceneRunOutcome {
    bool interrupted = false;     // stopped on request: no final packing, no metrics
    Packing packing;              // the final packing (SI)
    std::vector<Result> results;  // the scene's [[metric]]s on it, also written to out_dir/results.json
};

// Runs `scene` (as loaded from `scene_path` with `overrides`) into `out_dir`: its [protocol], or
// the plain job; then the scene's [[metric]]s into results.json and CSVs. A fresh protocol run
// first records scene.toml and overrides.txt (for --resume) and removes them again, with the folder
// if it made it, when the protocol refuses its parameters and has written nothing else. `resume`
// continues the protocol run checkpointed in out_dir. Throws UserError / NumericalError.
SceneRunOutcome run_scene(const Scene& scene, const Registry& registry, const std::string& scene_path,
                          const std::vector<std::string>& overrides, const std::string& out_dir, bool resume,
                          const SceneRunHooks& hooks);

}  // namespace packlab
