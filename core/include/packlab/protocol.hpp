// A protocol drives the engine through the stages of a method (the void expansion method is one).
#pragma once
#include <atomic>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include "packlab/error.hpp"
#include "packlab/packing.hpp"
#include "packlab/registry.hpp"
#include "packlab/scene.hpp"
#include "packlab/schema.hpp"

namespace packlab {

// What a protocol shows after each finished stage: for live views (the GUI) and tests.
struct StageSnapshot {
    std::string what;        // as on_stage, e.g. "cycle 3"
    // Estimated fraction of the whole run done, in [0, 1]; negative when the protocol cannot say
    // (the VEM past its estimate of the cycle count: a GUI shows a busy bar).
    double fraction = 0;
    Packing state;           // every particle now (voids included, as their own species), SI
};

struct ProtocolContext {
    const Scene* scene = nullptr;          // the whole validated scene
    const ParamSet* params = nullptr;      // its [protocol] table, validated against the protocol's schema
    const Registry* registry = nullptr;    // for provenance (plugins and versions)
    std::string out_dir;                   // where outputs go (created by the protocol when it has validated)
    std::string resume_dir;                // non-empty: continue the run checkpointed there
    std::ostream* log = nullptr;           // run log (stdout)
    bool terminal = false;                 // stderr is a terminal: progress may redraw one line
    // Set by Ctrl-C or a GUI's cancel: the protocol stops within about a second, discarding the
    // stage in progress, so that what is kept (checkpoint, last snapshot) is the last finished one.
    const std::atomic<bool>* stop_requested = nullptr;
    // Called after each finished stage/cycle with a short description (for the GUI and tests).
    std::function<void(const std::string& what)> on_stage;
    bool interrupted = false;              // set by the protocol when it stopped on stop_requested
    Packing result;                        // the final packing (SI), for the scene's [[metric]]s
    // When set, called after each finished stage (after on_stage) with the whole state. Building the
    // snapshot costs a copy of the particles, so protocols only do it when this is set.
    std::function<void(const StageSnapshot& snapshot)> on_snapshot;
    // API 2.1. Where per-stage progress lines go ("VEM cycle 3 ... CN ... ETA ..."): stderr for
    // packlab, the log pane for packlab-gui. With `terminal` a line may redraw the previous one
    // ("\r\033[K" in front, no newline). nullptr: std::cerr (a 2.0 host never sets it).
    std::ostream* progress_log = nullptr;
    // API 2.2. Set with `interrupted`: what the protocol's checkpoint holds, the stage a resume
    // continues after, in on_stage's words (e.g. "cycle 4"). Only the protocol knows: the VEM's
    // refinement trials are shown (snapshots) but never checkpointed, so after a stop while refining
    // cycle 5 the checkpoint holds cycle 4, not the last stage shown. Empty: it does not say (a 2.1
    // plugin never sets it).
    std::string kept;
};

class Protocol {
public:
    virtual ~Protocol() = default;
    // Run to the end (or to a stop request). Throws UserError for bad parameters (before writing
    // anything) and NumericalError when the computation degenerates.
    virtual void run(ProtocolContext& context) = 0;

    // Another engine runs the protocol (issue 16: LAMMPS under MPI, for sizes beyond one machine).
    // export_to writes into context.out_dir what `engine` needs to run the protocol as the scene
    // defines it, e.g. for "lammps" an input deck and a data file. import_from reads that engine's
    // output from the folder the export wrote and leaves context.out_dir and context.result as
    // run() leaves them (the packing files, run.json, the history), so that the metrics, the
    // reports and the GUI take it unchanged. Both throw UserError with the reason when the
    // protocol, or this scene, cannot be expressed for `engine`; protocols that export nothing
    // keep these defaults.
    virtual void export_to(const std::string& engine, ProtocolContext& /*context*/) {
        throw UserError("this protocol cannot be exported to " + engine);
    }
    virtual void import_from(const std::string& engine, const std::string& /*from*/, ProtocolContext& /*context*/) {
        throw UserError("this protocol cannot import the output of " + engine);
    }
};

}  // namespace packlab
