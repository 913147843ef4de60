// The VEM checkpoint: everything needed to continue a run bit-identically after a kill.
#pragma once
#include <cstdint>
#include <string>

#include "packlab/state.hpp"

namespace packlab::protocols {

struct VemCheckpoint {
    std::string scene;             // the normalised scene it belongs to (resume refuses another)
    std::int64_t blowups_done = 0; // blow-up steps finished
    std::int64_t cycles_done = 0;  // expansion cycles finished
    double engine_time = 0;        // reduced
    std::int64_t engine_steps = 0;
    double wall_seconds = 0;       // spent before the checkpoint
    std::string history_csv;       // the history rows so far (header included)
    State state;                   // every particle column, bit for bit
};

// Binary, written atomically; UserError for a missing, truncated or foreign file.
void save_checkpoint(const std::string& path, const VemCheckpoint& checkpoint);
VemCheckpoint load_checkpoint(const std::string& path);

}  // namespace packlab::protocols
