// A protocol drives the engine through the stages of a method (the void expansion method is one).
#pragma once
#include <atomic>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include "packlab/packing.hpp"
#include "packlab/registry.hpp"
#include "packlab/scene.hpp"
#include "packlab/schema.hpp"

namespace packlab {

struct ProtocolContext {
    const Scene* scene = nullptr;          // the whole validated scene
    const ParamSet* params = nullptr;      // its [protocol] table, validated against the protocol's schema
    const Registry* registry = nullptr;    // for provenance (plugins and versions)
    std::string out_dir;                   // where outputs go (created by the protocol when it has validated)
    std::string resume_dir;                // non-empty: continue the run checkpointed there
    std::ostream* log = nullptr;           // run log (stdout)
    bool terminal = false;                 // stderr is a terminal: progress may redraw one line
    const std::atomic<bool>* stop_requested = nullptr;  // set by Ctrl-C: stop at the next safe point
    // Called after each finished stage/cycle with a short description (for the GUI and tests).
    std::function<void(const std::string& what)> on_stage;
    bool interrupted = false;              // set by the protocol when it stopped on stop_requested
    Packing result;                        // the final packing (SI), for the scene's [[metric]]s
};

class Protocol {
public:
    virtual ~Protocol() = default;
    // Run to the end (or to a stop request). Throws UserError for bad parameters (before writing
    // anything) and NumericalError when the computation degenerates.
    virtual void run(ProtocolContext& context) = 0;
};

}  // namespace packlab
