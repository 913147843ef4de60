// VEM checkpoints as a small binary file: a magic line, counts, then raw columns.
#include "vem_checkpoint.hpp"

#include <cstring>
#include <fmt/format.h>
#include <fstream>
#include <sstream>

#include "packlab/error.hpp"
#include "packlab/packing.hpp"

namespace packlab::protocols {

namespace {
constexpr char magic[] = "packlab-vem-checkpoint 1\n";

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

struct Reader {
    const std::string& data;
    const std::string& path;
    std::size_t at = 0;
    void need(std::size_t n) {
        if (data.size() - at < n)
            throw UserError(fmt::format("{}: the checkpoint is truncated (needs {} more bytes at offset {})", path, n, at));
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
        std::string s = data.substr(at, n);
        at += n;
        return s;
    }
    template <class T>
    void get_column(std::vector<T>& c) {
        const auto n = get<std::uint64_t>();
        if (n > (data.size() - at) / sizeof(T)) need(n * sizeof(T));
        c.resize(n);
        std::memcpy(c.data(), data.data() + at, n * sizeof(T));
        at += n * sizeof(T);
    }
};
}  // namespace

void save_checkpoint(const std::string& path, const VemCheckpoint& c) {
    std::string out = magic;
    put_string(out, c.scene);
    put(out, c.blowups_done);
    put(out, c.cycles_done);
    put(out, c.engine_time);
    put(out, c.engine_steps);
    put(out, c.wall_seconds);
    put_string(out, c.history_csv);
    const State& s = c.state;
    put(out, static_cast<std::uint8_t>(s.has_rotation()));
    for (const auto* col : {&s.x, &s.y, &s.z, &s.vx, &s.vy, &s.vz, &s.fx, &s.fy, &s.fz, &s.radius, &s.mass,
                            &s.inv_mass, &s.wx, &s.wy, &s.wz, &s.tx, &s.ty, &s.tz})
        put_column(out, *col);
    put_column(out, s.species);
    put_column(out, s.id);
    write_file_atomically(path, out);
}

VemCheckpoint load_checkpoint(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw UserError(fmt::format("{}: no checkpoint to resume from", path));
    std::ostringstream buffer;
    buffer << in.rdbuf();
    const std::string data = buffer.str();
    if (data.compare(0, sizeof(magic) - 1, magic) != 0)
        throw UserError(fmt::format("{}: not a packlab VEM checkpoint", path));
    Reader r{data, path, sizeof(magic) - 1};
    VemCheckpoint c;
    c.scene = r.get_string();
    c.blowups_done = r.get<std::int64_t>();
    c.cycles_done = r.get<std::int64_t>();
    c.engine_time = r.get<double>();
    c.engine_steps = r.get<std::int64_t>();
    c.wall_seconds = r.get<double>();
    c.history_csv = r.get_string();
    State& s = c.state;
    const bool rotation = r.get<std::uint8_t>() != 0;
    for (auto* col : {&s.x, &s.y, &s.z, &s.vx, &s.vy, &s.vz, &s.fx, &s.fy, &s.fz, &s.radius, &s.mass, &s.inv_mass,
                      &s.wx, &s.wy, &s.wz, &s.tx, &s.ty, &s.tz})
        r.get_column(*col);
    r.get_column(s.species);
    r.get_column(s.id);
    if (rotation) s.enable_rotation();
    const std::size_t n = s.x.size();
    for (const auto* col : {&s.y, &s.z, &s.vx, &s.vy, &s.vz, &s.radius, &s.mass, &s.inv_mass})
        if (col->size() != n) throw UserError(fmt::format("{}: the checkpoint is corrupt (column sizes differ)", path));
    if (s.species.size() != n || s.id.size() != n)
        throw UserError(fmt::format("{}: the checkpoint is corrupt (column sizes differ)", path));
    if (r.at != data.size()) throw UserError(fmt::format("{}: the checkpoint has trailing bytes", path));
    return c;
}

}  // namespace packlab::protocols
