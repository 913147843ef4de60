// Random sequential addition on a cell grid, so each trial checks only nearby particles.
#include "packlab/placement.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <unistd.h>

#include "packlab/error.hpp"
#include "packlab/units.hpp"

namespace packlab {

bool place_random(State& state, const PeriodicBox& box, const std::vector<PlacementRequest>& requests, Random& rng,
                  std::int64_t max_attempts, const std::function<bool()>& stop) {
    double rmax = 0.0;
    for (double r : state.radius) rmax = std::max(rmax, r);
    std::int64_t total = 0;
    for (const auto& q : requests) {
        rmax = std::max(rmax, q.radius);
        total += q.count;
    }
    if (rmax <= 0.0 || total == 0) return true;
    const double L = box.edge();
    // Cells at least a diameter wide, so a trial checks only the 27 around it; but no more cells
    // than about twice the particles, or a big box of small particles would allocate an empty
    // grid of up to 512^3 cells (3 GB) before placing anything.
    const double particles = static_cast<double>(state.size()) + static_cast<double>(total);
    const double by_count = std::cbrt(2.0 * particles) + 1.0;
    const int n = std::max(1, static_cast<int>(std::min({L / (2.0 * rmax), by_count, 512.0})));
    const double inv_cell = n / L;
    std::vector<std::vector<std::int32_t>> cells(static_cast<std::size_t>(n) * n * n);
    auto cell_coord = [&](double v) { return std::clamp(static_cast<int>(v * inv_cell), 0, n - 1); };
    auto cell_of = [&](double px, double py, double pz) {
        return (static_cast<std::size_t>(cell_coord(pz)) * n + cell_coord(py)) * n + cell_coord(px);
    };
    for (std::size_t i = 0; i < state.size(); ++i)
        cells[cell_of(state.x[i], state.y[i], state.z[i])].push_back(static_cast<std::int32_t>(i));
    std::int64_t next_id = 1;
    for (auto v : state.id) next_id = std::max(next_id, v + 1);
    double occupied = 0.0;
    for (double r : state.radius) occupied += sphere_volume(r);

    // With n < 3 cells per edge the +-1 neighbourhood wraps onto itself: visit each cell once.
    const int reach = n < 3 ? 0 : 1;
    auto overlaps = [&](double px, double py, double pz, double pr) {
        const int cx = cell_coord(px), cy = cell_coord(py), cz = cell_coord(pz);
        auto test_cell = [&](std::size_t c) {
            for (std::int32_t j : cells[c]) {
                const double dx = box.image(px - state.x[j]), dy = box.image(py - state.y[j]), dz = box.image(pz - state.z[j]);
                const double touch = pr + state.radius[j];
                if (dx * dx + dy * dy + dz * dz < touch * touch) return true;
            }
            return false;
        };
        if (reach == 0) {
            for (std::size_t c = 0; c < cells.size(); ++c) if (test_cell(c)) return true;
            return false;
        }
        for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const std::size_t c = (static_cast<std::size_t>((cz + dz + n) % n) * n + (cy + dy + n) % n) * n + (cx + dx + n) % n;
                    if (test_cell(c)) return true;
                }
        return false;
    };

    // A stop request is honoured within a few thousand trials (milliseconds), however many
    // particles remain.
    constexpr std::int64_t stop_check_every = 4096;
    std::int64_t trials = 0;
    std::int64_t placed = 0;
    for (const auto& q : requests) {
        for (std::int64_t k = 0; k < q.count; ++k) {
            bool done = false;
            for (std::int64_t attempt = 0; attempt < max_attempts && !done; ++attempt) {
                if (++trials % stop_check_every == 0 && stop && stop()) return false;
                const double px = rng.uniform() * L, py = rng.uniform() * L, pz = rng.uniform() * L;
                if (overlaps(px, py, pz, q.radius)) continue;
                state.add(next_id++, q.species, px, py, pz, q.radius, q.mass);
                cells[cell_of(px, py, pz)].push_back(static_cast<std::int32_t>(state.size() - 1));
                occupied += sphere_volume(q.radius);
                done = true;
            }
            if (!done)
                throw UserError(fmt::format(
                    "random placement failed: placed {} of {} particles, then {} random positions in a row all "
                    "overlapped (volume fraction reached {:.4f}; random sequential addition jams near {})",
                    placed, total, max_attempts, occupied / box.volume(), rsa_jamming_limit));
            ++placed;
        }
    }
    return true;
}

// Per particle, in bytes, of one engine: the State columns (12 doubles, the species int and the
// id int64: 108 B; 6 doubles more with rotations), the engine's copies for the rebuild check and
// the force loop (4 doubles and a 64-byte record) and a full Verlet list of about 16 neighbours
// (an int32 index and an int64 id each; 3 doubles of shear spring more with friction), plus the
// row offsets. That is about 400 B, against the 420-500 B per particle measured (README,
// Performance: the whole process's growth with the system).
double estimated_memory_bytes(std::int64_t particles, int engine_copies, bool rotation) {
    constexpr double neighbours = 16;
    const double state = 108.0 + (rotation ? 48.0 : 0.0);
    double engine = 4 * 8.0 + 64.0 + neighbours * (4.0 + 8.0 + (rotation ? 24.0 : 0.0)) + 4.0;
    // Frictionless runs also keep the list regrouped for the vector force kernel: a slot index and a
    // pair type per neighbour, padded to the longest row of each group (about 1.5x), and counts.
    if (!rotation) engine += 1.5 * neighbours * 8.0 + 6.0;
    // The placement's cell grid: about two cells per particle (a vector header each) and the
    // cell entries on the heap.
    const double placement = 2 * 24.0 + 32.0;
    return static_cast<double>(particles) * (engine_copies * (state + engine) + placement);
}

double physical_memory_bytes() {
    const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
    if (pages <= 0 || page <= 0) return 0.0;
    return static_cast<double>(pages) * static_cast<double>(page);
}

std::string format_bytes(double bytes) {
    static const char* const units[] = {"B", "kB", "MB", "GB", "TB", "PB", "EB"};
    std::size_t k = 0;
    while (bytes >= 1000.0 && k + 1 < std::size(units)) {
        bytes /= 1000.0;
        ++k;
    }
    return fmt::format("{:.3g} {}", bytes, units[k]);
}

void require_memory(std::int64_t particles, int engine_copies, bool rotation, const std::string& what) {
    const double need = estimated_memory_bytes(particles, engine_copies, rotation);
    const double have = physical_memory_bytes();
    if (have > 0 && need > have)
        throw UserError(fmt::format("{} need about {} of memory ({} particles at about {:.0f} B each), more than this "
                                    "machine's {}: use fewer particles",
                                    what, format_bytes(need), particles, need / static_cast<double>(particles),
                                    format_bytes(have)));
}

}  // namespace packlab
