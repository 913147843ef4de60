// The frictionless contact-force loop for AVX2, 4 particles per step (simd_forces.hpp says why it
// is bit-identical to the scalar loop). Compiled with -mavx2 -ffp-contract=off; called only when
// the CPU has AVX2 (force_kernel.cpp).
#include <immintrin.h>

#include "simd_forces.hpp"

namespace packlab::simd {
namespace {

// Four fields of the 4 records body[j[0..3]] (half 0: x y z r, half 1: vx vy vz m), transposed:
// out[k] holds field k of all 4.
inline void load_transposed(const double* body, const std::int32_t* j, int half, __m256d out[4]) {
    const double* b = body + 4 * half;
    const __m256d r0 = _mm256_load_pd(b + 8 * static_cast<std::int64_t>(j[0]));
    const __m256d r1 = _mm256_load_pd(b + 8 * static_cast<std::int64_t>(j[1]));
    const __m256d r2 = _mm256_load_pd(b + 8 * static_cast<std::int64_t>(j[2]));
    const __m256d r3 = _mm256_load_pd(b + 8 * static_cast<std::int64_t>(j[3]));
    const __m256d t0 = _mm256_unpacklo_pd(r0, r1), t1 = _mm256_unpackhi_pd(r0, r1);
    const __m256d t2 = _mm256_unpacklo_pd(r2, r3), t3 = _mm256_unpackhi_pd(r2, r3);
    out[0] = _mm256_permute2f128_pd(t0, t2, 0x20);
    out[2] = _mm256_permute2f128_pd(t0, t2, 0x31);
    out[1] = _mm256_permute2f128_pd(t1, t3, 0x20);
    out[3] = _mm256_permute2f128_pd(t1, t3, 0x31);
}

// Minimum image, as PeriodicBox::image: subtract L above L/2, add L below -L/2 (one or neither).
inline __m256d image(__m256d d, __m256d edge, __m256d half, __m256d neg_half) {
    const __m256d above = _mm256_cmp_pd(d, half, _CMP_GT_OQ);
    const __m256d below = _mm256_cmp_pd(d, neg_half, _CMP_LT_OQ);
    d = _mm256_blendv_pd(d, _mm256_sub_pd(d, edge), above);
    return _mm256_blendv_pd(d, _mm256_add_pd(d, edge), below);
}

// The law of each lane's pair: one shared law, else a gather from the small table.
inline __m256d law(const double* table, const std::int32_t* pair) {
    if (pair == nullptr) return _mm256_set1_pd(table[0]);
    return _mm256_i32gather_pd(table, _mm_loadu_si128(reinterpret_cast<const __m128i*>(pair)), 8);
}

template <bool Viscous>
void forces(const ForceInput& in, std::int64_t g_begin, std::int64_t g_end) {
    const __m256d edge = _mm256_set1_pd(in.edge);
    const double h = 0.5 * in.edge;
    const __m256d half = _mm256_set1_pd(h), neg_half = _mm256_set1_pd(-h);
    const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0);
    for (std::int64_t g = g_begin; g < g_end; ++g) {
        const std::int64_t i0 = 4 * g;
        const std::int64_t left = in.n - i0;
        const __m256i valid = _mm256_cmpgt_epi64(_mm256_set1_epi64x(left), _mm256_set_epi64x(3, 2, 1, 0));
        const __m256d xi = _mm256_maskload_pd(in.x + i0, valid), yi = _mm256_maskload_pd(in.y + i0, valid);
        const __m256d zi = _mm256_maskload_pd(in.z + i0, valid), ri = _mm256_maskload_pd(in.r + i0, valid);
        __m256d vxi = zero, vyi = zero, vzi = zero, mi = zero;
        if constexpr (Viscous) {
            vxi = _mm256_maskload_pd(in.vx + i0, valid); vyi = _mm256_maskload_pd(in.vy + i0, valid);
            vzi = _mm256_maskload_pd(in.vz + i0, valid); mi = _mm256_maskload_pd(in.m + i0, valid);
        }
        const __m128i count = _mm_loadu_si128(reinterpret_cast<const __m128i*>(in.list.count + i0));
        __m256d fx = zero, fy = zero, fz = zero;
        const std::int32_t rows = in.list.rows[g];
        const std::int32_t* slots = in.list.slots + in.list.start[g];
        const std::int32_t* pairs = in.list.pair ? in.list.pair + in.list.start[g] : nullptr;
        for (std::int32_t row = 0; row < rows; ++row) {
            const std::int32_t* j = slots + 4 * row;
            prefetch_records(in, j, 4);
            const __m256d active =
                _mm256_castsi256_pd(_mm256_cvtepi32_epi64(_mm_cmpgt_epi32(count, _mm_set1_epi32(row))));
            __m256d p[4];
            load_transposed(in.body, j, 0, p);
            const __m256d dx = image(_mm256_sub_pd(xi, p[0]), edge, half, neg_half);
            const __m256d dy = image(_mm256_sub_pd(yi, p[1]), edge, half, neg_half);
            const __m256d dz = image(_mm256_sub_pd(zi, p[2]), edge, half, neg_half);
            const __m256d d2 = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)),
                                             _mm256_mul_pd(dz, dz));
            const __m256d touch = _mm256_add_pd(ri, p[3]);
            // Not (d2 >= touch^2), as the scalar loop's skip test, so a NaN counts as a contact.
            const __m256d contact =
                _mm256_and_pd(active, _mm256_cmp_pd(d2, _mm256_mul_pd(touch, touch), _CMP_NGE_UQ));
            if (_mm256_movemask_pd(contact) == 0) continue;
            __m256d d = _mm256_sqrt_pd(d2);
            __m256d nx, ny, nz, m_eff = zero;
            __m256d v[4];
            if constexpr (Viscous) {
                load_transposed(in.body, j, 1, v);
                // One division gives both 1/d and m_eff = m_i m_j / (m_i + m_j).
                const __m256d msum = _mm256_add_pd(mi, v[3]);
                const __m256d inv = _mm256_div_pd(one, _mm256_mul_pd(d, msum));
                const __m256d inv_d = _mm256_mul_pd(msum, inv);
                m_eff = _mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(mi, v[3]), d), inv);
                nx = _mm256_mul_pd(dx, inv_d); ny = _mm256_mul_pd(dy, inv_d); nz = _mm256_mul_pd(dz, inv_d);
            } else {
                const __m256d inv_d = _mm256_div_pd(one, d);
                nx = _mm256_mul_pd(dx, inv_d); ny = _mm256_mul_pd(dy, inv_d); nz = _mm256_mul_pd(dz, inv_d);
            }
            const int coincident = _mm256_movemask_pd(_mm256_and_pd(contact, _mm256_cmp_pd(d2, zero, _CMP_NGT_UQ)));
            if (coincident != 0) {
                // Identical centres (rare): as the scalar loop, push the lower id towards +x.
                alignas(32) double ax[4], ay[4], az[4], ad[4], am[4];
                _mm256_store_pd(ax, nx); _mm256_store_pd(ay, ny); _mm256_store_pd(az, nz);
                _mm256_store_pd(ad, d); _mm256_store_pd(am, m_eff);
                for (int l = 0; l < 4; ++l) {
                    if (!((coincident >> l) & 1)) continue;
                    const std::int64_t i = i0 + l;
                    const double mj = in.body[8 * static_cast<std::int64_t>(j[l]) + 7];
                    ad[l] = 0.0;
                    ax[l] = in.id[i] < in.id[j[l]] ? 1.0 : -1.0; ay[l] = 0.0; az[l] = 0.0;
                    am[l] = in.m[i] * mj / (in.m[i] + mj);
                }
                nx = _mm256_load_pd(ax); ny = _mm256_load_pd(ay); nz = _mm256_load_pd(az);
                d = _mm256_load_pd(ad); m_eff = _mm256_load_pd(am);
            }
            // Linear normal spring F_n = K_n delta along the line of centres (METHOD.md s.2).
            __m256d fn = _mm256_mul_pd(law(in.kn, pairs ? pairs + 4 * row : nullptr), _mm256_sub_pd(touch, d));
            if constexpr (Viscous) {
                const __m256d vn = _mm256_add_pd(
                    _mm256_add_pd(_mm256_mul_pd(_mm256_sub_pd(vxi, v[0]), nx), _mm256_mul_pd(_mm256_sub_pd(vyi, v[1]), ny)),
                    _mm256_mul_pd(_mm256_sub_pd(vzi, v[2]), nz));
                const __m256d gamma = law(in.gamma, pairs ? pairs + 4 * row : nullptr);
                fn = _mm256_sub_pd(fn, _mm256_mul_pd(_mm256_mul_pd(gamma, m_eff), vn));
            }
            fx = _mm256_blendv_pd(fx, _mm256_add_pd(fx, _mm256_mul_pd(fn, nx)), contact);
            fy = _mm256_blendv_pd(fy, _mm256_add_pd(fy, _mm256_mul_pd(fn, ny)), contact);
            fz = _mm256_blendv_pd(fz, _mm256_add_pd(fz, _mm256_mul_pd(fn, nz)), contact);
        }
        _mm256_maskstore_pd(in.fx + i0, valid, fx);
        _mm256_maskstore_pd(in.fy + i0, valid, fy);
        _mm256_maskstore_pd(in.fz + i0, valid, fz);
    }
}

}  // namespace

void forces_avx2(const ForceInput& in, std::int64_t g_begin, std::int64_t g_end) {
    if (in.viscous) forces<true>(in, g_begin, g_end);
    else forces<false>(in, g_begin, g_end);
}

}  // namespace packlab::simd
