// VEM checkpoints as a small binary file: a magic line, counts, raw columns, a checksum; validated on load.
#include "vem_checkpoint.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fmt/format.h>
#include <fstream>
#include <sstream>
#include <xxhash.h>

#include "packlab/error.hpp"
#include "packlab/packing.hpp"

namespace packlab::protocols {

namespace {
constexpr std::string_view magic_prefix = "packlab-vem-checkpoint ";
constexpr std::string_view magic = "packlab-vem-checkpoint 2\n";
constexpr int format_version = 2;
constexpr std::size_t checksum_size = sizeof(std::uint64_t);

template <class T>
void put(std::string& out, const T& v) { out.append(reinterpret_cast<const char*>(&v), sizeof(T)); }
void put_string(std::string& out, const std::string& s) {
    put(out, static_cast<std::uint64_t>(s.size()));
    out += s;
}
template <class T>
void put_column(std::string& out, const std::vector<T>& c) {
    put(out, static_cast<std::uint64_t>(c.size()));
    out.append(reinterpret_cast<const char*>(c.data()), c.size() * sizeof(T));
}

// The 18 double columns in file order, with the names the messages use.
struct DoubleColumn {
    const char* name;
    std::vector<double> State::*column;
};
constexpr DoubleColumn double_columns[] = {
    {"x", &State::x},   {"y", &State::y},   {"z", &State::z},           {"vx", &State::vx},
    {"vy", &State::vy}, {"vz", &State::vz}, {"fx", &State::fx},         {"fy", &State::fy},
    {"fz", &State::fz}, {"radius", &State::radius}, {"mass", &State::mass}, {"inv_mass", &State::inv_mass},
    {"wx", &State::wx}, {"wy", &State::wy}, {"wz", &State::wz},         {"tx", &State::tx},
    {"ty", &State::ty}, {"tz", &State::tz}};
constexpr std::size_t first_rotation_column = 12;  // wx..tz exist only with rotations

struct Reader {
    std::string_view data;
    const std::string& path;
    std::size_t at = 0;
    [[noreturn]] void truncated(std::uint64_t n) const {
        throw UserError(fmt::format("{} is corrupt: truncated (needs {} more bytes at offset {}, has {})", path, n, at,
                                    data.size() - at));
    }
    void need(std::uint64_t n) const {
        if (data.size() - at < n) truncated(n);
    }
    template <class T>
    T get() {
        need(sizeof(T));
        T v;
        std::memcpy(&v, data.data() + at, sizeof(T));
        at += sizeof(T);
        return v;
    }
    std::string get_string() {
        const auto n = get<std::uint64_t>();
        need(n);
        std::string s(data.substr(at, n));
        at += n;
        return s;
    }
    template <class T>
    void get_column(std::vector<T>& c) {
        const auto n = get<std::uint64_t>();
        // Compared by count, not bytes: n * sizeof(T) can wrap around for a damaged length.
        if (n > (data.size() - at) / sizeof(T)) truncated(n > SIZE_MAX / sizeof(T) ? SIZE_MAX : n * sizeof(T));
        c.resize(n);
        // An empty vector's data() may be null, and memcpy to null is undefined even for 0 bytes
        // (UBSan flagged every resume of a frictionless run: its rotation columns are empty).
        if (n > 0) std::memcpy(c.data(), data.data() + at, n * sizeof(T));
        at += n * sizeof(T);
    }
};

// Every column has one value per particle and every value is in its domain, or UserError naming
// the field: the engine and the protocol index these columns by particle without checking.
void validate(const VemCheckpoint& c, bool rotation, const std::string& path) {
    auto corrupt = [&](const std::string& what) { return UserError(fmt::format("{} is corrupt: {}", path, what)); };
    const State& s = c.state;
    const std::size_t n = s.x.size();
    auto length = [&](const char* name, std::size_t size, std::size_t want, const char* why) {
        if (size != want) throw corrupt(fmt::format("column {} has {} values, expected {} ({})", name, size, want, why));
    };
    for (std::size_t k = 0; k < std::size(double_columns); ++k) {
        const auto& col = double_columns[k];
        if (k < first_rotation_column) length(col.name, (s.*col.column).size(), n, "one per particle");
        else if (rotation) length(col.name, (s.*col.column).size(), n, "one per particle: the rotation flag is set");
        else length(col.name, (s.*col.column).size(), 0, "none: the rotation flag is not set");
    }
    length("species", s.species.size(), n, "one per particle");
    length("id", s.id.size(), n, "one per particle");

    if (c.blowups_done < 0) throw corrupt(fmt::format("blowups_done = {} (must be >= 0)", c.blowups_done));
    if (c.cycles_done < 0) throw corrupt(fmt::format("cycles_done = {} (must be >= 0)", c.cycles_done));
    if (c.engine_steps < 0) throw corrupt(fmt::format("engine_steps = {} (must be >= 0)", c.engine_steps));
    if (!(std::isfinite(c.engine_time) && c.engine_time >= 0))
        throw corrupt(fmt::format("engine_time = {} (must be finite and >= 0)", c.engine_time));
    if (!(std::isfinite(c.wall_seconds) && c.wall_seconds >= 0))
        throw corrupt(fmt::format("wall_seconds = {} (must be finite and >= 0)", c.wall_seconds));

    for (const auto& col : double_columns) {
        const std::vector<double>& v = s.*col.column;
        for (std::size_t i = 0; i < v.size(); ++i)
            if (!std::isfinite(v[i])) throw corrupt(fmt::format("{}[{}] = {} (must be finite)", col.name, i, v[i]));
    }
    for (std::size_t i = 0; i < n; ++i) {
        if (!(s.radius[i] > 0)) throw corrupt(fmt::format("radius[{}] = {} (must be > 0)", i, s.radius[i]));
        if (!(s.mass[i] > 0)) throw corrupt(fmt::format("mass[{}] = {} (must be > 0)", i, s.mass[i]));
        // Every writer sets inv_mass = 1.0 / mass, so the bits must agree exactly.
        if (s.inv_mass[i] != 1.0 / s.mass[i])
            throw corrupt(fmt::format("inv_mass[{}] = {} (must be 1 / mass[{}] = {})", i, s.inv_mass[i], i,
                                      1.0 / s.mass[i]));
        if (s.species[i] < 0 || s.species[i] >= vem_species_count)
            throw corrupt(fmt::format("species[{}] = {} (must be 0 (structural) or 1 (void))", i, s.species[i]));
        if (s.id[i] < 0) throw corrupt(fmt::format("id[{}] = {} (must be >= 0)", i, s.id[i]));
    }
    std::vector<std::int64_t> ids = s.id;
    std::sort(ids.begin(), ids.end());
    if (const auto dup = std::adjacent_find(ids.begin(), ids.end()); dup != ids.end())
        throw corrupt(fmt::format("id {} occurs more than once (ids must be unique)", *dup));
}
}  // namespace

std::uint64_t checkpoint_checksum(std::string_view bytes) { return XXH3_64bits(bytes.data(), bytes.size()); }

std::string encode_checkpoint(const VemCheckpoint& c) {
    std::string out(magic);
    put_string(out, c.scene);
    put(out, c.blowups_done);
    put(out, c.cycles_done);
    put(out, c.engine_time);
    put(out, c.engine_steps);
    put(out, c.wall_seconds);
    put_string(out, c.history_csv);
    const State& s = c.state;
    put(out, static_cast<std::uint8_t>(s.has_rotation()));
    for (const auto& col : double_columns) put_column(out, s.*col.column);
    put_column(out, s.species);
    put_column(out, s.id);
    put(out, checkpoint_checksum(out));
    return out;
}

VemCheckpoint decode_checkpoint(std::string_view data, const std::string& path) {
    // A file cut inside the magic line (an empty file after a full disk, say) is ours, truncated.
    if (data.size() < magic.size() && magic.starts_with(data))
        throw UserError(fmt::format("{} is corrupt: truncated ({} bytes)", path, data.size()));
    if (!data.starts_with(magic_prefix)) throw UserError(fmt::format("{}: not a packlab VEM checkpoint", path));
    if (!data.starts_with(magic)) {
        // The version token, quoted safely: a damaged file must not put raw bytes into the message.
        std::string version;
        for (char ch : data.substr(magic_prefix.size(), 8)) {
            if (ch == '\n') break;
            version += (ch >= '!' && ch <= '~') ? ch : '?';
        }
        throw UserError(fmt::format("{}: a checkpoint of another packlab version (format {}; this version reads format "
                                    "{}); it cannot be resumed: start the run again",
                                    path, version, format_version));
    }
    if (data.size() < magic.size() + checksum_size)
        throw UserError(fmt::format("{} is corrupt: truncated ({} bytes, too short to hold a checksum)", path,
                                    data.size()));
    const std::string_view signed_bytes = data.substr(0, data.size() - checksum_size);
    std::uint64_t stored = 0;
    std::memcpy(&stored, data.data() + signed_bytes.size(), checksum_size);
    if (stored != checkpoint_checksum(signed_bytes))
        throw UserError(fmt::format("{} is corrupt: checksum mismatch (the file was truncated or changed after it was "
                                    "written); it cannot be resumed", path));

    Reader r{signed_bytes, path, magic.size()};
    VemCheckpoint c;
    c.scene = r.get_string();
    c.blowups_done = r.get<std::int64_t>();
    c.cycles_done = r.get<std::int64_t>();
    c.engine_time = r.get<double>();
    c.engine_steps = r.get<std::int64_t>();
    c.wall_seconds = r.get<double>();
    c.history_csv = r.get_string();
    const auto rotation_flag = r.get<std::uint8_t>();
    if (rotation_flag > 1) throw UserError(fmt::format("{} is corrupt: rotation flag = {} (must be 0 or 1)", path, rotation_flag));
    State& s = c.state;
    for (const auto& col : double_columns) r.get_column(s.*col.column);
    r.get_column(s.species);
    r.get_column(s.id);
    if (r.at != signed_bytes.size())
        throw UserError(fmt::format("{} is corrupt: {} bytes after the last column", path, signed_bytes.size() - r.at));
    validate(c, rotation_flag == 1, path);
    // After validation: the rotation columns already have one value per particle, so this only sets the flag.
    if (rotation_flag == 1) s.enable_rotation();
    return c;
}

void save_checkpoint(const std::string& path, const VemCheckpoint& c) { write_file_atomically(path, encode_checkpoint(c)); }

VemCheckpoint load_checkpoint(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw UserError(fmt::format("{}: no checkpoint to resume from", path));
    std::ostringstream buffer;
    buffer << in.rdbuf();
    return decode_checkpoint(buffer.str(), path);
}

}  // namespace packlab::protocols
