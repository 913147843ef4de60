// The frictionless contact-force loop for AVX-512F, 8 particles per step (simd_forces.hpp says
// why it is bit-identical to the scalar loop). Compiled with -mavx512f -ffp-contract=off; called
// only when the CPU has AVX-512F (force_kernel.cpp).
#include <immintrin.h>

#include "simd_forces.hpp"

namespace packlab::simd {
namespace {

// Four fields (the first half of each record, x y z r, or the second, vx vy vz m) of the 8
// records body[j[0..7]], transposed: out[k] holds field k of all 8, lane l from record j[l].
// 4 inserts, 4 unpacks and 4 two-source permutes instead of 32 scalar loads or 4 gathers.
inline void load_transposed(const double* body, const std::int32_t* j, int half, __m512d out[4]) {
    const double* b = body + 4 * half;
    auto row = [&](int l) { return b + 8 * static_cast<std::int64_t>(j[l]); };
    const __m512d a0 = _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_load_pd(row(0))), _mm256_load_pd(row(4)), 1);
    const __m512d a1 = _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_load_pd(row(1))), _mm256_load_pd(row(5)), 1);
    const __m512d a2 = _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_load_pd(row(2))), _mm256_load_pd(row(6)), 1);
    const __m512d a3 = _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_load_pd(row(3))), _mm256_load_pd(row(7)), 1);
    // t0 = [j0.f0 j1.f0 j0.f2 j1.f2 | j4.f0 j5.f0 j4.f2 j5.f2], t1 the same with f1 and f3.
    const __m512d t0 = _mm512_unpacklo_pd(a0, a1), t1 = _mm512_unpackhi_pd(a0, a1);
    const __m512d t2 = _mm512_unpacklo_pd(a2, a3), t3 = _mm512_unpackhi_pd(a2, a3);
    const __m512i even = _mm512_set_epi64(13, 12, 5, 4, 9, 8, 1, 0);
    const __m512i odd = _mm512_set_epi64(15, 14, 7, 6, 11, 10, 3, 2);
    out[0] = _mm512_permutex2var_pd(t0, even, t2);
    out[2] = _mm512_permutex2var_pd(t0, odd, t2);
    out[1] = _mm512_permutex2var_pd(t1, even, t3);
    out[3] = _mm512_permutex2var_pd(t1, odd, t3);
}

// Minimum image, as PeriodicBox::image: subtract L above L/2, add L below -L/2 (one or neither).
inline __m512d image(__m512d d, __m512d edge, __m512d half, __m512d neg_half) {
    const __mmask8 above = _mm512_cmp_pd_mask(d, half, _CMP_GT_OQ);
    const __mmask8 below = _mm512_cmp_pd_mask(d, neg_half, _CMP_LT_OQ);
    d = _mm512_mask_sub_pd(d, above, d, edge);
    return _mm512_mask_add_pd(d, below, d, edge);
}

// The law of each lane's pair: one shared law, a register lookup for up to 8 pair types, a gather
// beyond.
inline __m512d law(const double* table, int types, const std::int32_t* pair) {
    if (pair == nullptr) return _mm512_set1_pd(table[0]);
    const __m256i p = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(pair));
    if (types <= 8)
        return _mm512_permutexvar_pd(_mm512_cvtepi32_epi64(p),
                                     _mm512_maskz_loadu_pd(static_cast<__mmask8>((1u << types) - 1u), table));
    return _mm512_i32gather_pd(p, table, 8);
}

template <bool Viscous>
void forces(const ForceInput& in, std::int64_t g_begin, std::int64_t g_end) {
    const __m512d edge = _mm512_set1_pd(in.edge);
    const double h = 0.5 * in.edge;
    const __m512d half = _mm512_set1_pd(h), neg_half = _mm512_set1_pd(-h);
    const __m512d zero = _mm512_setzero_pd(), one = _mm512_set1_pd(1.0);
    for (std::int64_t g = g_begin; g < g_end; ++g) {
        const std::int64_t i0 = 8 * g;
        const std::int64_t left = in.n - i0;
        const __mmask8 valid = left >= 8 ? static_cast<__mmask8>(0xFF) : static_cast<__mmask8>((1u << left) - 1u);
        const __m512d xi = _mm512_maskz_loadu_pd(valid, in.x + i0), yi = _mm512_maskz_loadu_pd(valid, in.y + i0);
        const __m512d zi = _mm512_maskz_loadu_pd(valid, in.z + i0), ri = _mm512_maskz_loadu_pd(valid, in.r + i0);
        __m512d vxi = zero, vyi = zero, vzi = zero, mi = zero;
        if constexpr (Viscous) {
            vxi = _mm512_maskz_loadu_pd(valid, in.vx + i0); vyi = _mm512_maskz_loadu_pd(valid, in.vy + i0);
            vzi = _mm512_maskz_loadu_pd(valid, in.vz + i0); mi = _mm512_maskz_loadu_pd(valid, in.m + i0);
        }
        const __m512i count = _mm512_cvtepi32_epi64(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(in.list.count + i0)));
        __m512d fx = zero, fy = zero, fz = zero;
        const std::int32_t rows = in.list.rows[g];
        const std::int32_t* slots = in.list.slots + in.list.start[g];
        const std::int32_t* pairs = in.list.pair ? in.list.pair + in.list.start[g] : nullptr;
        for (std::int32_t row = 0; row < rows; ++row) {
            const std::int32_t* j = slots + 8 * row;
            prefetch_records(in, j, 8);
            const __mmask8 active = _mm512_cmpgt_epi64_mask(count, _mm512_set1_epi64(row));
            __m512d p[4];
            load_transposed(in.body, j, 0, p);
            const __m512d dx = image(_mm512_sub_pd(xi, p[0]), edge, half, neg_half);
            const __m512d dy = image(_mm512_sub_pd(yi, p[1]), edge, half, neg_half);
            const __m512d dz = image(_mm512_sub_pd(zi, p[2]), edge, half, neg_half);
            const __m512d d2 = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)),
                                             _mm512_mul_pd(dz, dz));
            const __m512d touch = _mm512_add_pd(ri, p[3]);
            // Not (d2 >= touch^2), as the scalar loop's skip test, so a NaN counts as a contact.
            const __mmask8 contact = _mm512_mask_cmp_pd_mask(active, d2, _mm512_mul_pd(touch, touch), _CMP_NGE_UQ);
            if (contact == 0) continue;
            __m512d d = _mm512_sqrt_pd(d2);
            __m512d nx, ny, nz, m_eff = zero;
            __m512d v[4];
            if constexpr (Viscous) {
                load_transposed(in.body, j, 1, v);
                // One division gives both 1/d and m_eff = m_i m_j / (m_i + m_j).
                const __m512d msum = _mm512_add_pd(mi, v[3]);
                const __m512d inv = _mm512_div_pd(one, _mm512_mul_pd(d, msum));
                const __m512d inv_d = _mm512_mul_pd(msum, inv);
                m_eff = _mm512_mul_pd(_mm512_mul_pd(_mm512_mul_pd(mi, v[3]), d), inv);
                nx = _mm512_mul_pd(dx, inv_d); ny = _mm512_mul_pd(dy, inv_d); nz = _mm512_mul_pd(dz, inv_d);
            } else {
                const __m512d inv_d = _mm512_div_pd(one, d);
                nx = _mm512_mul_pd(dx, inv_d); ny = _mm512_mul_pd(dy, inv_d); nz = _mm512_mul_pd(dz, inv_d);
            }
            const __mmask8 coincident = _mm512_mask_cmp_pd_mask(contact, d2, zero, _CMP_NGT_UQ);
            if (coincident != 0) {
                // Identical centres (rare): as the scalar loop, push the lower id towards +x.
                alignas(64) double ax[8], ay[8], az[8], ad[8], am[8];
                _mm512_store_pd(ax, nx); _mm512_store_pd(ay, ny); _mm512_store_pd(az, nz);
                _mm512_store_pd(ad, d); _mm512_store_pd(am, m_eff);
                for (int l = 0; l < 8; ++l) {
                    if (!((coincident >> l) & 1)) continue;
                    const std::int64_t i = i0 + l;
                    const double mj = in.body[8 * static_cast<std::int64_t>(j[l]) + 7];
                    ad[l] = 0.0;
                    ax[l] = in.id[i] < in.id[j[l]] ? 1.0 : -1.0; ay[l] = 0.0; az[l] = 0.0;
                    am[l] = in.m[i] * mj / (in.m[i] + mj);
                }
                nx = _mm512_load_pd(ax); ny = _mm512_load_pd(ay); nz = _mm512_load_pd(az);
                d = _mm512_load_pd(ad); m_eff = _mm512_load_pd(am);
            }
            // Linear normal spring F_n = K_n delta along the line of centres (METHOD.md s.2).
            __m512d fn = _mm512_mul_pd(law(in.kn, in.pair_types, pairs ? pairs + 8 * row : nullptr),
                                       _mm512_sub_pd(touch, d));
            if constexpr (Viscous) {
                const __m512d vn = _mm512_add_pd(
                    _mm512_add_pd(_mm512_mul_pd(_mm512_sub_pd(vxi, v[0]), nx), _mm512_mul_pd(_mm512_sub_pd(vyi, v[1]), ny)),
                    _mm512_mul_pd(_mm512_sub_pd(vzi, v[2]), nz));
                const __m512d gamma = law(in.gamma, in.pair_types, pairs ? pairs + 8 * row : nullptr);
                fn = _mm512_sub_pd(fn, _mm512_mul_pd(_mm512_mul_pd(gamma, m_eff), vn));
            }
            fx = _mm512_mask_add_pd(fx, contact, fx, _mm512_mul_pd(fn, nx));
            fy = _mm512_mask_add_pd(fy, contact, fy, _mm512_mul_pd(fn, ny));
            fz = _mm512_mask_add_pd(fz, contact, fz, _mm512_mul_pd(fn, nz));
        }
        _mm512_mask_storeu_pd(in.fx + i0, valid, fx);
        _mm512_mask_storeu_pd(in.fy + i0, valid, fy);
        _mm512_mask_storeu_pd(in.fz + i0, valid, fz);
    }
}

// 8 vectors of 8 lanes -> 8 vectors, out[p] lane k = in[k] lane p (fields to records).
inline void transpose8(const __m512d in[8], __m512d out[8]) {
    const __m512d t0 = _mm512_unpacklo_pd(in[0], in[1]), t1 = _mm512_unpackhi_pd(in[0], in[1]);
    const __m512d t2 = _mm512_unpacklo_pd(in[2], in[3]), t3 = _mm512_unpackhi_pd(in[2], in[3]);
    const __m512d t4 = _mm512_unpacklo_pd(in[4], in[5]), t5 = _mm512_unpackhi_pd(in[4], in[5]);
    const __m512d t6 = _mm512_unpacklo_pd(in[6], in[7]), t7 = _mm512_unpackhi_pd(in[6], in[7]);
    const __m512d u0 = _mm512_shuffle_f64x2(t0, t2, 0x88), u1 = _mm512_shuffle_f64x2(t0, t2, 0xDD);
    const __m512d u2 = _mm512_shuffle_f64x2(t1, t3, 0x88), u3 = _mm512_shuffle_f64x2(t1, t3, 0xDD);
    const __m512d u4 = _mm512_shuffle_f64x2(t4, t6, 0x88), u5 = _mm512_shuffle_f64x2(t4, t6, 0xDD);
    const __m512d u6 = _mm512_shuffle_f64x2(t5, t7, 0x88), u7 = _mm512_shuffle_f64x2(t5, t7, 0xDD);
    out[0] = _mm512_shuffle_f64x2(u0, u4, 0x88); out[4] = _mm512_shuffle_f64x2(u0, u4, 0xDD);
    out[2] = _mm512_shuffle_f64x2(u1, u5, 0x88); out[6] = _mm512_shuffle_f64x2(u1, u5, 0xDD);
    out[1] = _mm512_shuffle_f64x2(u2, u6, 0x88); out[5] = _mm512_shuffle_f64x2(u2, u6, 0xDD);
    out[3] = _mm512_shuffle_f64x2(u3, u7, 0x88); out[7] = _mm512_shuffle_f64x2(u3, u7, 0xDD);
}

// PeriodicBox::wrap_near, then PeriodicBox::wrap for a lane that moved more than a box edge (an
// unstable run: the finite check reports it).
inline __m512d wrap(__m512d x, __m512d edge, double edge_scalar) {
    const __m512d zero = _mm512_setzero_pd();
    const __mmask8 above = _mm512_cmp_pd_mask(x, edge, _CMP_GE_OQ);
    const __mmask8 below = _mm512_cmp_pd_mask(x, zero, _CMP_LT_OQ);
    x = _mm512_mask_sub_pd(x, above, x, edge);
    x = _mm512_mask_add_pd(x, below, x, edge);
    const __mmask8 outside = static_cast<__mmask8>(_mm512_cmp_pd_mask(x, zero, _CMP_NGE_UQ) |
                                                   _mm512_cmp_pd_mask(x, edge, _CMP_NLT_UQ));
    if (outside == 0) return x;
    alignas(64) double v[8];
    _mm512_store_pd(v, x);
    for (int l = 0; l < 8; ++l) {
        if (!((outside >> l) & 1)) continue;
        double w = __builtin_fmod(v[l], edge_scalar);
        if (w < 0.0) w += edge_scalar;
        if (w >= edge_scalar) w = 0.0;
        v[l] = w;
    }
    return _mm512_load_pd(v);
}

// F -= alpha |F| sign(v), sign(v) = (v > 0) - (v < 0), as the scalar step.
inline __m512d local_damp(__m512d g, __m512d f, __m512d v, __m512d alpha) {
    const __m512d zero = _mm512_setzero_pd();
    __m512d sign = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(v, zero, _CMP_GT_OQ), zero, _mm512_set1_pd(1.0));
    sign = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(v, zero, _CMP_LT_OQ), sign, _mm512_set1_pd(-1.0));
    const __m512d magnitude = _mm512_castsi512_pd(
        _mm512_and_epi64(_mm512_castpd_si512(f), _mm512_set1_epi64(0x7FFFFFFFFFFFFFFFLL)));
    return _mm512_sub_pd(g, _mm512_mul_pd(_mm512_mul_pd(alpha, magnitude), sign));
}

template <bool Local, bool GlobalViscous>
double update(const UpdateInput& in, std::int64_t g_begin, std::int64_t g_end) {
    const __m512d edge = _mm512_set1_pd(in.edge);
    const double h = 0.5 * in.edge;
    const __m512d half = _mm512_set1_pd(h), neg_half = _mm512_set1_pd(-h);
    const __m512d dt = _mm512_set1_pd(in.dt), alpha = _mm512_set1_pd(in.local_damping);
    const __m512d c = _mm512_set1_pd(in.viscous_damping);
    __m512d largest = _mm512_setzero_pd();
    for (std::int64_t g = g_begin; g < g_end; ++g) {
        const std::int64_t i0 = 8 * g;
        const std::int64_t left = in.n - i0;
        if (left <= 0) break;
        const __mmask8 valid = left >= 8 ? static_cast<__mmask8>(0xFF) : static_cast<__mmask8>((1u << left) - 1u);
        auto load = [&](const double* p) { return _mm512_maskz_loadu_pd(valid, p + i0); };
        const __m512d fx = load(in.fx), fy = load(in.fy), fz = load(in.fz);
        __m512d vx = load(in.vx), vy = load(in.vy), vz = load(in.vz);
        const __m512d m = load(in.m), inv_m = load(in.inv_m);
        __m512d gx = fx, gy = fy, gz = fz;
        if constexpr (Local) {
            gx = local_damp(gx, fx, vx, alpha); gy = local_damp(gy, fy, vy, alpha); gz = local_damp(gz, fz, vz, alpha);
        }
        if constexpr (GlobalViscous) {
            const __m512d cm = _mm512_mul_pd(c, m);
            gx = _mm512_sub_pd(gx, _mm512_mul_pd(cm, vx));
            gy = _mm512_sub_pd(gy, _mm512_mul_pd(cm, vy));
            gz = _mm512_sub_pd(gz, _mm512_mul_pd(cm, vz));
        }
        vx = _mm512_add_pd(vx, _mm512_mul_pd(_mm512_mul_pd(dt, gx), inv_m));
        vy = _mm512_add_pd(vy, _mm512_mul_pd(_mm512_mul_pd(dt, gy), inv_m));
        vz = _mm512_add_pd(vz, _mm512_mul_pd(_mm512_mul_pd(dt, gz), inv_m));
        const __m512d xn = wrap(_mm512_add_pd(load(in.x), _mm512_mul_pd(dt, vx)), edge, in.edge);
        const __m512d yn = wrap(_mm512_add_pd(load(in.y), _mm512_mul_pd(dt, vy)), edge, in.edge);
        const __m512d zn = wrap(_mm512_add_pd(load(in.z), _mm512_mul_pd(dt, vz)), edge, in.edge);
        _mm512_mask_storeu_pd(in.vx + i0, valid, vx); _mm512_mask_storeu_pd(in.vy + i0, valid, vy);
        _mm512_mask_storeu_pd(in.vz + i0, valid, vz);
        _mm512_mask_storeu_pd(in.x + i0, valid, xn); _mm512_mask_storeu_pd(in.y + i0, valid, yn);
        _mm512_mask_storeu_pd(in.z + i0, valid, zn);
        const __m512d fields[8] = {xn, yn, zn, load(in.r), vx, vy, vz, m};
        __m512d records[8];
        transpose8(fields, records);
        for (int l = 0; l < 8; ++l)
            if ((valid >> l) & 1) _mm512_store_pd(in.body + 8 * (i0 + l), records[l]);
        const __m512d ddx = image(_mm512_sub_pd(xn, load(in.x0)), edge, half, neg_half);
        const __m512d ddy = image(_mm512_sub_pd(yn, load(in.y0)), edge, half, neg_half);
        const __m512d ddz = image(_mm512_sub_pd(zn, load(in.z0)), edge, half, neg_half);
        const __m512d disp2 = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(ddx, ddx), _mm512_mul_pd(ddy, ddy)),
                                            _mm512_mul_pd(ddz, ddz));
        // std::max(largest, disp2): take disp2 where largest < disp2 (a NaN never wins).
        largest = _mm512_mask_mov_pd(largest, _mm512_mask_cmp_pd_mask(valid, largest, disp2, _CMP_LT_OQ), disp2);
    }
    alignas(64) double lanes[8];
    _mm512_store_pd(lanes, largest);
    double out = 0.0;
    for (double v : lanes) out = out < v ? v : out;
    return out;
}

}  // namespace

double update_avx512(const UpdateInput& in, std::int64_t g_begin, std::int64_t g_end) {
    const bool local = in.local_damping > 0.0, viscous = in.viscous_damping > 0.0;
    if (local && viscous) return update<true, true>(in, g_begin, g_end);
    if (local) return update<true, false>(in, g_begin, g_end);
    if (viscous) return update<false, true>(in, g_begin, g_end);
    return update<false, false>(in, g_begin, g_end);
}

void forces_avx512(const ForceInput& in, std::int64_t g_begin, std::int64_t g_end) {
    if (in.viscous) forces<true>(in, g_begin, g_end);
    else forces<false>(in, g_begin, g_end);
}

}  // namespace packlab::simd
