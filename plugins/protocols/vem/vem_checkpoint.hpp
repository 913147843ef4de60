// The VEM checkpoint: everything needed to continue a run bit-identically after a kill.
#pragma once
#include <cstdint>
#include <string>
#include <string_view>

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

// The VEM's species indices are 0 (structural) and 1 (void); a checkpoint holding any other is refused.
inline constexpr int vem_species_count = 2;

// File layout (format 2): the line "packlab-vem-checkpoint 2\n", the payload (counts, strings and
// columns, each column as a u64 length and raw values), then 8 bytes: checkpoint_checksum() of
// everything before them (machine byte order, like the columns). A resumed run trusts every
// value, so the loader trusts none unchecked: the checksum catches damage after writing, the
// length and domain validation a file that was written wrong (crafted, or by a buggy writer).
std::uint64_t checkpoint_checksum(std::string_view bytes);  // XXH3_64bits

std::string encode_checkpoint(const VemCheckpoint& checkpoint);
// `path` only names the file in messages. UserError ("PATH is corrupt: ...") for a truncated or
// damaged file, a checksum mismatch, a column of the wrong length or a value outside its domain;
// UserError for a foreign file or another format version.
VemCheckpoint decode_checkpoint(std::string_view bytes, const std::string& path);

// Binary, written atomically; UserError for a missing file and everything decode_checkpoint refuses.
void save_checkpoint(const std::string& path, const VemCheckpoint& checkpoint);
VemCheckpoint load_checkpoint(const std::string& path);

}  // namespace packlab::protocols
