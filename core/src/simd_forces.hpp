// The frictionless contact-force loop in vector form (AVX2: 4 particles per step, AVX-512: 8), for
// the engine's runtime dispatch (force_kernel.hpp). Internal to packlab_core.
//
// The vector loop takes W particles i at once, one per lane, and walks their neighbour lists side
// by side: step m takes every lane's m-th neighbour. Each lane therefore adds its pair forces in the
// same order as the scalar loop (its list, sorted by id) with the same IEEE operations (no fused
// multiply-add: these files and engine.cpp are compiled with -ffp-contract=off), so the forces are
// bit-identical to the scalar path's. Gathers are slow with ~10 neighbours per particle
// (shared/docs/PERFORMANCE.md), so each neighbour's 64-byte record is loaded whole and the W
// records are transposed in registers.
//
// The vector files are compiled with -mavx2 / -mavx512f and may only be called on a CPU that has
// them; they include no standard-library header with inline code, so no instantiation compiled for
// AVX can be picked by the linker for the portable code.
#pragma once
#include <cstdint>
#include <xmmintrin.h>

namespace packlab::simd {

// The neighbour list in groups of W consecutive particles, lane-interleaved: the m-th neighbour of
// particle g*W + l is slots[start[g] + m*W + l], for m < count[g*W + l]; rows[g] is the largest
// count in group g. Slots past a particle's count hold a valid index (never read as a neighbour).
// pair (optional) holds each slot's pair type s_i * n_species + s_j, parallel to slots.
struct GroupedList {
    const std::int32_t* start = nullptr;
    const std::int32_t* rows = nullptr;
    const std::int32_t* count = nullptr;  // padded to a whole number of groups with zeros
    const std::int32_t* slots = nullptr;
    const std::int32_t* pair = nullptr;   // null: every listed pair has the same law (index 0)
    std::int64_t size = 0;                // slots in all (for reading ahead without leaving them)
};

struct ForceInput {
    std::int64_t n = 0;
    // Particle columns (the i side), read W at a time.
    const double* x = nullptr; const double* y = nullptr; const double* z = nullptr; const double* r = nullptr;
    const double* vx = nullptr; const double* vy = nullptr; const double* vz = nullptr; const double* m = nullptr;
    const std::int64_t* id = nullptr;
    // The neighbour side: 8 doubles per particle, x y z r vx vy vz m, 64-byte aligned.
    const double* body = nullptr;
    GroupedList list;
    // Contact laws by pair type: series normal stiffness and gamma_n.
    const double* kn = nullptr;
    const double* gamma = nullptr;
    int pair_types = 1;     // entries of kn and gamma
    bool viscous = false;   // gamma_n m_eff v_n term present
    double edge = 0.0;      // periodic box edge
    // Output: the contact force on each particle, written for every particle of the groups done.
    double* fx = nullptr; double* fy = nullptr; double* fz = nullptr;
};

// The update after the forces, as the scalar step does it: damping, central differences, wrapping,
// the neighbour records, and the displacement since the last rebuild.
struct UpdateInput {
    std::int64_t n = 0;
    double* x = nullptr; double* y = nullptr; double* z = nullptr;
    double* vx = nullptr; double* vy = nullptr; double* vz = nullptr;
    const double* fx = nullptr; const double* fy = nullptr; const double* fz = nullptr;
    const double* r = nullptr; const double* m = nullptr; const double* inv_m = nullptr;
    const double* x0 = nullptr; const double* y0 = nullptr; const double* z0 = nullptr;  // at the last rebuild
    double* body = nullptr;     // records written: x y z r vx vy vz m
    double dt = 0.0, local_damping = 0.0, viscous_damping = 0.0, edge = 0.0;
};

// How far ahead, in neighbour slots, the vector loops ask for the neighbours' records. At 1e6
// particles the records a group reads are mostly out of the near caches and each load waited for
// memory; asked for this many slots early (8 rows of 8 lanes) they arrive in time. Measured on
// dense.data x 64 (bench/README.md, "Scaling with N"): CPU ms per step 64 with none, 55 at 16
// slots ahead, 52 at 32, 41-43 at 64 to 128; no change at 16000 particles.
constexpr std::int64_t prefetch_slots = 64;

// Asks for the records of the w neighbours at row_slots[prefetch_slots ..] (this group's next rows
// or the next group's: the groups' slots follow each other), unless that is past the list. No
// arithmetic changes, so neither do the results. Static, so each vector file keeps its own copy
// compiled for its instruction set (an inline function would be merged into one by the linker,
// possibly the AVX-512 one called on an AVX2 CPU).
static inline void prefetch_records(const ForceInput& in, const std::int32_t* row_slots, int w) {
    const std::int64_t ahead = (row_slots - in.list.slots) + prefetch_slots;
    if (ahead + w > in.list.size) return;
    for (int l = 0; l < w; ++l)
        _mm_prefetch(reinterpret_cast<const char*>(in.body + 8 * static_cast<std::int64_t>(in.list.slots[ahead + l])),
                     _MM_HINT_T0);
}

// Update particles [8 g_begin, 8 g_end) (clipped to n); returns the largest squared displacement
// from x0 among them (0 if none).
double update_avx512(const UpdateInput& in, std::int64_t g_begin, std::int64_t g_end);

// Contact forces of groups [g_begin, g_end) of W = 8 (AVX-512F) or 4 (AVX2) particles.
void forces_avx512(const ForceInput& in, std::int64_t g_begin, std::int64_t g_end);
void forces_avx2(const ForceInput& in, std::int64_t g_begin, std::int64_t g_end);

}  // namespace packlab::simd
