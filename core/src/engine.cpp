// The DEM step: pair forces over the full Verlet list, damping, central-difference update.
#include "packlab/engine.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <omp.h>
#include <stdexcept>

#include "packlab/error.hpp"
#include "packlab/units.hpp"
#include "simd_forces.hpp"

namespace packlab {

double sphere_mass(double radius, double density) { return sphere_volume(radius) * density; }

namespace {
// Series combination of two springs: K = k_i k_j / (k_i + k_j) (METHOD.md s.2); 0 if either is 0.
double series(double a, double b) { return (a > 0.0 && b > 0.0) ? a * b / (a + b) : 0.0; }
double sign(double v) { return (v > 0.0) - (v < 0.0); }
}  // namespace

Engine::Engine(EngineConfig config, State state) : m_config(std::move(config)), m_state(std::move(state)) {
    m_ns = static_cast<int>(m_config.species.size());
    if (m_ns == 0) throw std::invalid_argument("the engine needs at least one species");
    if (m_config.laws.size() != static_cast<std::size_t>(m_ns * m_ns))
        throw std::invalid_argument("contact-law table has the wrong size");
    if (!(m_config.box_edge > 0.0)) throw std::invalid_argument("box edge must be positive");
    if (!(m_config.skin > 0.0)) throw std::invalid_argument("neighbour skin must be positive");
    m_box = PeriodicBox(m_config.box_edge);
    // Every loop below and in the step indexes all columns by particle: one short column would be
    // read or written out of bounds (a State assembled by hand or from a damaged file).
    const std::size_t n = m_state.size();
    auto column = [&](const char* name, std::size_t size, std::size_t want) {
        if (size != want)
            throw std::invalid_argument(fmt::format("state column {} has {} values, expected {}", name, size, want));
    };
    const State& s = m_state;
    for (const auto& [name, c] : {std::pair{"y", &s.y}, {"z", &s.z}, {"vx", &s.vx}, {"vy", &s.vy}, {"vz", &s.vz},
                                  {"fx", &s.fx}, {"fy", &s.fy}, {"fz", &s.fz}, {"radius", &s.radius},
                                  {"mass", &s.mass}, {"inv_mass", &s.inv_mass}})
        column(name, c->size(), n);
    column("species", s.species.size(), n);
    column("id", s.id.size(), n);
    // Without rotations the rotational columns must be empty (permute and resize skip them).
    for (const auto& [name, c] : {std::pair{"wx", &s.wx}, {"wy", &s.wy}, {"wz", &s.wz}, {"tx", &s.tx},
                                  {"ty", &s.ty}, {"tz", &s.tz}})
        column(name, c->size(), s.has_rotation() ? n : 0);
    for (std::size_t i = 0; i < m_state.size(); ++i) {
        if (m_state.species[i] < 0 || m_state.species[i] >= m_ns)
            throw std::invalid_argument(fmt::format("particle {} has species index {}, but there are {} species",
                                                    m_state.id[i], m_state.species[i], m_ns));
        if (!(m_state.radius[i] > 0.0) || !std::isfinite(m_state.radius[i]))
            throw std::invalid_argument(fmt::format("particle {} has radius {}", m_state.id[i], m_state.radius[i]));
        for (double v : {m_state.x[i], m_state.y[i], m_state.z[i]})
            if (!std::isfinite(v)) throw std::invalid_argument(fmt::format("particle {} has a non-finite position", m_state.id[i]));
        m_state.x[i] = m_box.wrap(m_state.x[i]);
        m_state.y[i] = m_box.wrap(m_state.y[i]);
        m_state.z[i] = m_box.wrap(m_state.z[i]);
    }
    compute_pair_tables();
    if (m_shear && !m_state.has_rotation()) m_state.enable_rotation();
    m_kernel = m_shear ? ForceKernel::scalar : selected_force_kernel();
    radii_changed();
}

void Engine::compute_pair_tables() {
    const auto n2 = static_cast<std::size_t>(m_ns * m_ns);
    m_pairs.n_species = m_ns;
    m_pairs.listed.assign(n2, 0);
    m_kn.assign(n2, 0.0); m_ks.assign(n2, 0.0); m_gamma.assign(n2, 0.0); m_mu.assign(n2, 0.0);
    m_shear = false;
    m_viscous_normal = false;
    for (int a = 0; a < m_ns; ++a)
        for (int b = 0; b < m_ns; ++b) {
            const PairLaw& law = m_config.law(a, b);
            const PairLaw& mirror = m_config.law(b, a);
            if (law.present != mirror.present || law.friction != mirror.friction ||
                law.viscous_normal != mirror.viscous_normal)
                throw std::invalid_argument("contact-law table is not symmetric");
            if (!law.present) continue;
            const auto p = static_cast<std::size_t>(a * m_ns + b);
            m_pairs.listed[p] = 1;
            m_kn[p] = series(m_config.species[a].normal_stiffness, m_config.species[b].normal_stiffness);
            if (!(m_kn[p] > 0.0))
                throw std::invalid_argument(fmt::format("species '{}' and '{}' have a contact law but no normal stiffness",
                                                        m_config.species[a].name, m_config.species[b].name));
            m_ks[p] = series(m_config.species[a].shear_stiffness, m_config.species[b].shear_stiffness);
            m_gamma[p] = law.viscous_normal;
            m_mu[p] = law.friction;
            // Shear springs exist only where both friction and shear stiffness do (METHOD.md s.2).
            if (law.friction > 0.0 && m_ks[p] > 0.0) m_shear = true;
            if (law.viscous_normal > 0.0) m_viscous_normal = true;
        }
    // One law for every listed pair lets the vector kernels broadcast it instead of looking it up.
    m_uniform_law = true;
    std::size_t first = n2;
    for (std::size_t p = 0; p < n2; ++p) {
        if (!m_pairs.listed[p]) continue;
        if (first == n2) first = p;
        else if (m_kn[p] != m_kn[first] || m_gamma[p] != m_gamma[first]) m_uniform_law = false;
    }
}

void Engine::radii_changed() {
    for (std::size_t i = 0; i < m_state.size(); ++i) {
        const double m = sphere_mass(m_state.radius[i], m_config.species[m_state.species[i]].density);
        if (!(m > 0.0) || !std::isfinite(m))
            throw std::invalid_argument(fmt::format("particle {} has mass {}", m_state.id[i], m));
        m_state.mass[i] = m;
        m_state.inv_mass[i] = 1.0 / m;
    }
    compute_time_step();
    // Growth since the last rebuild counts against the skin like displacement does.
    if (m_list.particles != static_cast<std::int64_t>(m_state.size()) || m_r0.size() != m_state.size()) {
        rebuild();
        return;
    }
    m_growth = 0.0;
    for (std::size_t i = 0; i < m_state.size(); ++i) m_growth = std::max(m_growth, m_state.radius[i] - m_r0[i]);
    if (needs_rebuild()) rebuild();
}

void Engine::set_species_density(int species, double density) {
    if (species < 0 || species >= m_ns) throw std::invalid_argument(fmt::format("no species {}", species));
    if (!(density > 0.0) || !std::isfinite(density))
        throw std::invalid_argument(fmt::format("species '{}': density {} is not positive",
                                                m_config.species[species].name, density));
    m_config.species[species].density = density;
    radii_changed();
}

void Engine::compute_time_step() {
    if (m_config.fixed_time_step > 0.0) {
        m_dt = m_config.fixed_time_step;
        return;
    }
    // Critical step of a linear spring between the lightest particles of each pair type:
    // sqrt(m_eff / K); the step is a safety fraction of the smallest (METHOD.md s.2, s.3).
    std::vector<double> lightest(static_cast<std::size_t>(m_ns), 0.0);
    for (std::size_t i = 0; i < m_state.size(); ++i) {
        double& l = lightest[m_state.species[i]];
        l = (l == 0.0) ? m_state.mass[i] : std::min(l, m_state.mass[i]);
    }
    double critical = INFINITY;
    for (int a = 0; a < m_ns; ++a)
        for (int b = 0; b < m_ns; ++b) {
            const auto p = static_cast<std::size_t>(a * m_ns + b);
            if (!m_pairs.listed[p] || lightest[a] == 0.0 || lightest[b] == 0.0) continue;
            const double m_eff = lightest[a] * lightest[b] / (lightest[a] + lightest[b]);
            critical = std::min(critical, std::sqrt(m_eff / m_kn[p]));
            // Rotation about a contact: moment of inertia 2/5 m r^2 against K_s r^2.
            if (m_shear && m_ks[p] > 0.0) critical = std::min(critical, std::sqrt(0.4 * m_eff / m_ks[p]));
        }
    // No contacts possible (one particle, or no laws): any step is stable; use 1 time unit.
    m_dt = std::isfinite(critical) ? m_config.safety * critical : m_config.safety;
}

// A pair listed at distance d0 >= r_i + r_j + skin can since have closed in by at most the two
// displacements plus the two radius growths: rebuild before that can reach the skin.
bool Engine::needs_rebuild() const { return beyond_skin(m_disp); }
bool Engine::beyond_skin(double displacement) const { return 2.0 * (displacement + m_growth) >= m_config.skin; }

void Engine::rebuild() {
    check_finite();
    const std::size_t N = m_state.size();
    std::vector<std::int32_t> order;
    if (m_config.sort_spatially && N > 1) {
        double rmax = 0.0;
        for (double r : m_state.radius) rmax = std::max(rmax, r);
        order = spatial_order(m_state, m_box, 2.0 * rmax + m_config.skin);
        m_state.permute(order);
    }
    // With shear history the old list is kept to carry the springs over; without, its storage is
    // reused (fresh buffers cost page faults every rebuild).
    GroupedNeighborList old;
    if (m_shear) {
        old = std::move(m_list);
        m_list = GroupedNeighborList{};
    }
    std::vector<double> old_sx = std::move(m_shear_x), old_sy = std::move(m_shear_y), old_sz = std::move(m_shear_z);
    std::vector<std::int64_t> old_ids = std::move(m_list_ids);
    try {
        // Straight into the force loop's layout: the vector kernels' groups (with each slot's pair
        // type when the laws differ), or compressed rows (width 1) for the scalar loop.
        const int width = m_kernel == ForceKernel::avx512 ? 8 : m_kernel == ForceKernel::avx2 ? 4 : 1;
        const bool pair_types = m_kernel != ForceKernel::scalar && !m_uniform_law;
        build_neighbor_list(m_state, m_box, m_config.skin, m_pairs, width, pair_types, m_list, runs_parallel());
    } catch (const std::invalid_argument& e) {
        throw UserError(fmt::format("the periodic box is too small for these particles: {}", e.what()));
    }
    if (m_shear) {
        // Carry each contact's shear force over to the new list (both lists are sorted by id; with
        // friction the list is the scalar loop's, width 1).
        const std::size_t slots = m_list.neighbors.size();
        m_shear_x.assign(slots, 0.0); m_shear_y.assign(slots, 0.0); m_shear_z.assign(slots, 0.0);
        m_list_ids.resize(slots);
        for (std::size_t k = 0; k < slots; ++k) m_list_ids[k] = m_state.id[m_list.neighbors[k]];
        const bool had_history = old.particles == static_cast<std::int64_t>(N) && !old_ids.empty();
        for (std::size_t i = 0; had_history && i < N; ++i) {
            const std::size_t before = order.empty() ? i : static_cast<std::size_t>(order[i]);
            std::int32_t a = old.start[before];
            const std::int32_t a_end = a + old.count[before];
            for (std::int32_t k = m_list.start[i]; k < m_list.start[i] + m_list.count[i]; ++k) {
                while (a < a_end && old_ids[a] < m_list_ids[k]) ++a;
                if (a < a_end && old_ids[a] == m_list_ids[k]) {
                    m_shear_x[k] = old_sx[a]; m_shear_y[k] = old_sy[a]; m_shear_z[k] = old_sz[a];
                }
            }
        }
    }
    m_x0 = m_state.x; m_y0 = m_state.y; m_z0 = m_state.z; m_r0 = m_state.radius;
    refresh_bodies();
    m_disp = 0.0;
    m_growth = 0.0;
    ++m_rebuilds;
}

void Engine::refresh_bodies() {
    const State& s = m_state;
    m_body.resize(s.size());
    for (std::size_t i = 0; i < s.size(); ++i)
        m_body[i] = Body{s.x[i], s.y[i], s.z[i], s.radius[i], s.vx[i], s.vy[i], s.vz[i], s.mass[i]};
}

void Engine::check_finite() const {
    for (std::size_t i = 0; i < m_state.size(); ++i) {
        if (!std::isfinite(m_state.x[i]) || !std::isfinite(m_state.y[i]) || !std::isfinite(m_state.z[i]) ||
            !std::isfinite(m_state.vx[i]) || !std::isfinite(m_state.vy[i]) || !std::isfinite(m_state.vz[i]))
            throw NumericalError(fmt::format(
                "particle {} has a non-finite position or velocity after {} steps (time step {} reduced units): "
                "the integration became unstable; lower [integrator] safety", m_state.id[i], m_steps, m_dt));
    }
}

template <bool Viscous, bool Shear, bool Local, bool GlobalViscous>
std::int64_t Engine::step_kernel(std::int64_t max_steps) {
    const auto n = static_cast<std::int64_t>(m_state.size());
    State& s = m_state;
    double* __restrict x = s.x.data(); double* __restrict y = s.y.data(); double* __restrict z = s.z.data();
    double* __restrict vx = s.vx.data(); double* __restrict vy = s.vy.data(); double* __restrict vz = s.vz.data();
    double* __restrict fx = s.fx.data(); double* __restrict fy = s.fy.data(); double* __restrict fz = s.fz.data();
    const double* __restrict r = s.radius.data();
    const double* __restrict m = s.mass.data();
    const double* __restrict inv_m = s.inv_mass.data();
    const int* __restrict sp = s.species.data();
    const std::int64_t* __restrict id = s.id.data();
    // The scalar loop's list has width 1: particle i's row is nb[row_start[i] .. row_start[i] + listed[i]).
    const std::int32_t* __restrict row_start = m_list.start.data();
    const std::int32_t* __restrict listed = m_list.count.data();
    const std::int32_t* __restrict nb = m_list.neighbors.data();
    const double* __restrict kn = m_kn.data();
    const double* __restrict ks = m_ks.data();
    const double* __restrict gamma = m_gamma.data();
    const double* __restrict mu = m_mu.data();
    double* wx = s.wx.data(); double* wy = s.wy.data(); double* wz = s.wz.data();
    double* tx = s.tx.data(); double* ty = s.ty.data(); double* tz = s.tz.data();
    double* shx = m_shear_x.data(); double* shy = m_shear_y.data(); double* shz = m_shear_z.data();
    Body* __restrict body = m_body.data();
    const double* x0 = m_x0.data(); const double* y0 = m_y0.data(); const double* z0 = m_z0.data();
    const int ns = m_ns;
    const double dt = m_dt;
    const double alpha = m_config.local_damping;
    const double c_visc = m_config.viscous_damping;
    const PeriodicBox box = m_box;

    simd::ForceInput vec;
    if (!Shear && m_kernel != ForceKernel::scalar) {
        vec.n = n;
        vec.x = x; vec.y = y; vec.z = z; vec.r = r; vec.vx = vx; vec.vy = vy; vec.vz = vz; vec.m = m; vec.id = id;
        vec.body = reinterpret_cast<const double*>(body);
        vec.list = {m_list.start.data(), m_list.rows.data(), m_list.count.data(), m_list.neighbors.data(),
                    m_list.pair.empty() ? nullptr : m_list.pair.data(),
                    static_cast<std::int64_t>(m_list.neighbors.size())};
        // With one law, entry 0 holds it (pair types then all read index 0).
        std::size_t first = 0;
        while (m_uniform_law && first + 1 < m_pairs.listed.size() && !m_pairs.listed[first]) ++first;
        vec.kn = kn + (m_uniform_law ? first : 0);
        vec.gamma = gamma + (m_uniform_law ? first : 0);
        vec.pair_types = m_ns * m_ns;
        vec.viscous = Viscous;
        vec.edge = box.edge();
        vec.fx = fx; vec.fy = fy; vec.fz = fz;
    }
    simd::UpdateInput upd;
    upd.n = n;
    upd.x = x; upd.y = y; upd.z = z; upd.vx = vx; upd.vy = vy; upd.vz = vz; upd.fx = fx; upd.fy = fy; upd.fz = fz;
    upd.r = r; upd.m = m; upd.inv_m = inv_m; upd.x0 = x0; upd.y0 = y0; upd.z0 = z0;
    upd.body = reinterpret_cast<double*>(body);
    upd.dt = dt;
    upd.local_damping = Local ? alpha : 0.0;
    upd.viscous_damping = GlobalViscous ? c_visc : 0.0;
    upd.edge = box.edge();
    const std::int64_t groups = m_list.groups();
    const bool avx512 = m_kernel == ForceKernel::avx512;

    // One parallel region for a run of steps (until a rebuild is due or max_steps are done): per
    // step the threads meet twice (the forces are known; the update is done and the displacement
    // known) instead of three times with a region per step (start, forces, end). With passive
    // waiting each meeting is a sleep and a wake-up, which was most of what the second thread lost
    // on the 16000-particle peer workloads (bench/README.md).
    const int team = runs_parallel() ? omp_get_max_threads() : 1;
    // Each thread's largest squared displacement of a step, alternate halves on alternate steps
    // (so a thread may write the next step's while another still reads this one's), a cache line
    // per thread.
    constexpr int pad = 8;
    std::vector<double> step_max(static_cast<std::size_t>(2 * team * pad), 0.0);
    std::int64_t steps_out = 0;
    double max_disp = 0.0;
#pragma omp parallel num_threads(team) if (team > 1)
    {
    const int nth_team = omp_get_num_threads(), me = omp_get_thread_num();
    std::int64_t done = 0;
    double largest = 0.0;
    while (done < max_steps) {
        if (!Shear && m_kernel != ForceKernel::scalar) {
            // The vector kernel over this thread's share of the groups (as schedule(static) would
            // split them); each particle's force is independent of the split.
            const std::int64_t nth = omp_get_num_threads(), tid = omp_get_thread_num();
            const std::int64_t g0 = groups * tid / nth, g1 = groups * (tid + 1) / nth;
            if (avx512) simd::forces_avx512(vec, g0, g1);
            else simd::forces_avx2(vec, g0, g1);
#pragma omp barrier
        } else {
#pragma omp for schedule(static)
        for (std::int64_t i = 0; i < n; ++i) {
            const Body bi = body[i];
            const double xi = bi.x, yi = bi.y, zi = bi.z, ri = bi.r;
            const int row = sp[i] * ns;
            double fxi = 0.0, fyi = 0.0, fzi = 0.0;
            double txi = 0.0, tyi = 0.0, tzi = 0.0;
            for (std::int32_t k = row_start[i]; k < row_start[i] + listed[i]; ++k) {
                const std::int32_t j = nb[k];
                const Body& bj = body[j];
                const double dx = box.image(xi - bj.x);
                const double dy = box.image(yi - bj.y);
                const double dz = box.image(zi - bj.z);
                const double d2 = dx * dx + dy * dy + dz * dz;
                const double touch = ri + bj.r;
                // A branch, not a select: in loose packings most listed pairs are out of contact,
                // and skipping their square root and division is what pays (measured).
                if (d2 >= touch * touch) {
                    if constexpr (Shear) { shx[k] = 0.0; shy[k] = 0.0; shz[k] = 0.0; }
                    continue;
                }
                const int p = row + sp[j];
                double nx, ny, nz, d;
                double m_eff = 0.0;
                if (d2 > 0.0) {
                    d = std::sqrt(d2);
                    if constexpr (Viscous) {
                        // One division gives both 1/d and m_eff = m_i m_j / (m_i + m_j).
                        const double inv = 1.0 / (d * (bi.m + bj.m));
                        const double inv_d = (bi.m + bj.m) * inv;
                        m_eff = bi.m * bj.m * d * inv;
                        nx = dx * inv_d; ny = dy * inv_d; nz = dz * inv_d;
                    } else {
                        const double inv_d = 1.0 / d;
                        nx = dx * inv_d; ny = dy * inv_d; nz = dz * inv_d;
                    }
                } else {
                    // Identical centres: the direction is undefined; push the lower id towards +x
                    // (antisymmetric, so the pair still conserves momentum).
                    d = 0.0;
                    nx = id[i] < id[j] ? 1.0 : -1.0; ny = 0.0; nz = 0.0;
                    m_eff = bi.m * bj.m / (bi.m + bj.m);
                }
                // Linear normal spring F_n = K_n delta along the line of centres (METHOD.md s.2).
                const double fn_elastic = kn[p] * (touch - d);
                double fn = fn_elastic;
                if constexpr (Viscous) {
                    const double vn = (bi.vx - bj.vx) * nx + (bi.vy - bj.vy) * ny + (bi.vz - bj.vz) * nz;
                    fn -= gamma[p] * m_eff * vn;
                }
                fxi += fn * nx; fyi += fn * ny; fzi += fn * nz;
                if constexpr (Shear) {
                    // Incremental shear spring with a Coulomb limit (Cundall and Strack 1979):
                    // the stored force is projected onto the current tangent plane, incremented by
                    // -K_s v_t dt, and capped at mu |F_n|.
                    double sx = shx[k], sy = shy[k], sz = shz[k];
                    const double sn = sx * nx + sy * ny + sz * nz;
                    sx -= sn * nx; sy -= sn * ny; sz -= sn * nz;
                    const double rj = r[j];
                    const double ax = ri * wx[i] + rj * wx[j], ay = ri * wy[i] + rj * wy[j], az = ri * wz[i] + rj * wz[j];
                    // Relative velocity of the contact points: v_i - v_j - (r_i w_i + r_j w_j) x n.
                    double vrx = vx[i] - vx[j] - (ay * nz - az * ny);
                    double vry = vy[i] - vy[j] - (az * nx - ax * nz);
                    double vrz = vz[i] - vz[j] - (ax * ny - ay * nx);
                    const double vrn = vrx * nx + vry * ny + vrz * nz;
                    vrx -= vrn * nx; vry -= vrn * ny; vrz -= vrn * nz;
                    sx -= ks[p] * vrx * dt; sy -= ks[p] * vry * dt; sz -= ks[p] * vrz * dt;
                    const double limit = mu[p] * std::fabs(fn_elastic);
                    const double s2 = sx * sx + sy * sy + sz * sz;
                    if (s2 > limit * limit) {
                        const double scale = s2 > 0.0 ? limit / std::sqrt(s2) : 0.0;
                        sx *= scale; sy *= scale; sz *= scale;
                    }
                    shx[k] = sx; shy[k] = sy; shz[k] = sz;
                    fxi += sx; fyi += sy; fzi += sz;
                    // Torque of the shear force at the contact point -r_i n: -r_i (n x S).
                    txi -= ri * (ny * sz - nz * sy);
                    tyi -= ri * (nz * sx - nx * sz);
                    tzi -= ri * (nx * sy - ny * sx);
                }
            }
            fx[i] = fxi; fy[i] = fyi; fz[i] = fzi;
            if constexpr (Shear) { tx[i] = txi; ty[i] = tyi; tz[i] = tzi; }
        }
        }  // scalar loop
        // Every force is known: now damp and move (central differences: v at half steps).
        double mine = 0.0;
        if (!Shear && avx512) {
            // The same update 8 particles at a time (bit-identical: the same operations per lane).
            const std::int64_t nth = omp_get_num_threads(), tid = omp_get_thread_num();
            mine = simd::update_avx512(upd, groups * tid / nth, groups * (tid + 1) / nth);
        } else {
#pragma omp for schedule(static) nowait
        for (std::int64_t i = 0; i < n; ++i) {
            double gx = fx[i], gy = fy[i], gz = fz[i];
            if constexpr (Local) {
                // PFC local damping, component by component: F -= alpha |F| sign(v).
                gx -= alpha * std::fabs(fx[i]) * sign(vx[i]);
                gy -= alpha * std::fabs(fy[i]) * sign(vy[i]);
                gz -= alpha * std::fabs(fz[i]) * sign(vz[i]);
            }
            if constexpr (GlobalViscous) {
                gx -= c_visc * m[i] * vx[i]; gy -= c_visc * m[i] * vy[i]; gz -= c_visc * m[i] * vz[i];
            }
            vx[i] += dt * gx * inv_m[i]; vy[i] += dt * gy * inv_m[i]; vz[i] += dt * gz * inv_m[i];
            double xn = box.wrap_near(x[i] + dt * vx[i]);
            double yn = box.wrap_near(y[i] + dt * vy[i]);
            double zn = box.wrap_near(z[i] + dt * vz[i]);
            // A particle that moved more than a box edge in one step (an unstable run) still
            // lands in the box; the finite check then reports the instability.
            if (!(xn >= 0.0 && xn < box.edge())) xn = box.wrap(xn);
            if (!(yn >= 0.0 && yn < box.edge())) yn = box.wrap(yn);
            if (!(zn >= 0.0 && zn < box.edge())) zn = box.wrap(zn);
            x[i] = xn; y[i] = yn; z[i] = zn;
            body[i] = Body{xn, yn, zn, r[i], vx[i], vy[i], vz[i], m[i]};
            if constexpr (Shear) {
                const double inertia = 0.4 * m[i] * r[i] * r[i];
                double ux = tx[i], uy = ty[i], uz = tz[i];
                if constexpr (Local) {
                    ux -= alpha * std::fabs(tx[i]) * sign(wx[i]);
                    uy -= alpha * std::fabs(ty[i]) * sign(wy[i]);
                    uz -= alpha * std::fabs(tz[i]) * sign(wz[i]);
                }
                wx[i] += dt * ux / inertia; wy[i] += dt * uy / inertia; wz[i] += dt * uz / inertia;
            }
            const double ddx = box.image(xn - x0[i]), ddy = box.image(yn - y0[i]), ddz = box.image(zn - z0[i]);
            const double disp2 = ddx * ddx + ddy * ddy + ddz * ddz;
            mine = std::max(mine, disp2);
        }
        }  // scalar update
        // The step's largest displacement, the same on every thread (the max of the threads'
        // maxima is the max over all particles, in any order), and with it the same decision.
        const int half = static_cast<int>(done & 1);
        step_max[static_cast<std::size_t>((half * team + me) * pad)] = mine;
#pragma omp barrier
        largest = 0.0;
        for (int t = 0; t < nth_team; ++t)
            largest = std::max(largest, step_max[static_cast<std::size_t>((half * team + t) * pad)]);
        ++done;
        if (beyond_skin(std::sqrt(largest))) break;
    }
    if (me == 0) {
        steps_out = done;
        max_disp = largest;
    }
    }
    // Current displacement from the rebuild positions is what bounds how far a pair can have
    // closed in since then, so no running maximum is needed.
    m_disp = std::sqrt(max_disp);
    return steps_out;
}

}  // namespace packlab

namespace packlab {

void Engine::run(std::int64_t steps) {
    using Kernel = std::int64_t (Engine::*)(std::int64_t);
    // One instantiation per combination of effects, so the hot loop never branches on an effect
    // the scene does not have.
    static constexpr Kernel kernels[16] = {
        &Engine::step_kernel<false, false, false, false>, &Engine::step_kernel<false, false, false, true>,
        &Engine::step_kernel<false, false, true, false>,  &Engine::step_kernel<false, false, true, true>,
        &Engine::step_kernel<false, true, false, false>,  &Engine::step_kernel<false, true, false, true>,
        &Engine::step_kernel<false, true, true, false>,   &Engine::step_kernel<false, true, true, true>,
        &Engine::step_kernel<true, false, false, false>,  &Engine::step_kernel<true, false, false, true>,
        &Engine::step_kernel<true, false, true, false>,   &Engine::step_kernel<true, false, true, true>,
        &Engine::step_kernel<true, true, false, false>,   &Engine::step_kernel<true, true, false, true>,
        &Engine::step_kernel<true, true, true, false>,    &Engine::step_kernel<true, true, true, true>,
    };
    const int index = (m_viscous_normal ? 8 : 0) | (m_shear ? 4 : 0) | (m_config.local_damping > 0.0 ? 2 : 0) |
                      (m_config.viscous_damping > 0.0 ? 1 : 0);
    const Kernel kernel = kernels[index];
    // The caller may have edited the state since the last run (velocities, positions).
    refresh_bodies();
    constexpr std::int64_t finite_check_every = 1000;
    // The kernel runs steps until a rebuild is due, up to the next finite check at most: the same
    // checks after the same steps as one step at a time.
    for (std::int64_t left = steps; left > 0;) {
        const std::int64_t chunk = std::min(left, finite_check_every - m_steps % finite_check_every);
        const std::int64_t done = (this->*kernel)(chunk);
        for (std::int64_t k = 0; k < done; ++k) m_time += m_dt;  // the clock as step by step
        m_steps += done;
        left -= done;
        if (needs_rebuild()) rebuild();
        else if (m_steps % finite_check_every == 0) check_finite();
    }
    check_finite();
}

Diagnostics Engine::diagnostics() const {
    Diagnostics out;
    const State& s = m_state;
    const std::size_t N = s.size();
    double overlap_sum = 0.0, force_sum = 0.0, unbalanced_sum = 0.0;
    for (std::size_t i = 0; i < N; ++i) {
        const double m = s.mass[i];
        double ke = 0.5 * m * (s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i] + s.vz[i] * s.vz[i]);
        if (s.has_rotation()) {
            const double inertia = 0.4 * m * s.radius[i] * s.radius[i];
            ke += 0.5 * inertia * (s.wx[i] * s.wx[i] + s.wy[i] * s.wy[i] + s.wz[i] * s.wz[i]);
        }
        out.kinetic_energy += ke;
        out.momentum[0] += m * s.vx[i]; out.momentum[1] += m * s.vy[i]; out.momentum[2] += m * s.vz[i];
        unbalanced_sum += std::sqrt(s.fx[i] * s.fx[i] + s.fy[i] * s.fy[i] + s.fz[i] * s.fz[i]);
        if (!std::isfinite(s.x[i] + s.y[i] + s.z[i] + s.vx[i] + s.vy[i] + s.vz[i])) ++out.non_finite;
        for (std::int32_t nth = 0; nth < m_list.count[i]; ++nth) {
            const std::int64_t k = m_list.slot(static_cast<std::int64_t>(i), nth);
            const std::int32_t j = m_list.neighbors[static_cast<std::size_t>(k)];
            if (s.id[j] < s.id[i]) continue;  // each pair once
            const double dx = m_box.image(s.x[i] - s.x[j]), dy = m_box.image(s.y[i] - s.y[j]),
                         dz = m_box.image(s.z[i] - s.z[j]);
            const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
            const double touch = s.radius[i] + s.radius[j];
            if (d >= touch) continue;
            const auto p = static_cast<std::size_t>(s.species[i] * m_ns + s.species[j]);
            const double delta = touch - d;
            ++out.contacts;
            out.strain_energy += 0.5 * m_kn[p] * delta * delta;
            double f2 = m_kn[p] * delta * m_kn[p] * delta;
            if (m_shear && m_ks[p] > 0.0) {
                const double s2 = m_shear_x[k] * m_shear_x[k] + m_shear_y[k] * m_shear_y[k] + m_shear_z[k] * m_shear_z[k];
                out.strain_energy += 0.5 * s2 / m_ks[p];
                f2 += s2;
            }
            force_sum += std::sqrt(f2);
            const double fraction = delta / touch;  // delta over the pair's mean diameter (r_i + r_j)
            overlap_sum += fraction;
            out.max_overlap = std::max(out.max_overlap, fraction);
        }
    }
    if (out.contacts > 0) {
        out.mean_overlap = overlap_sum / static_cast<double>(out.contacts);
        out.mean_force = force_sum / static_cast<double>(out.contacts);
    }
    if (N > 0) out.mean_unbalanced = unbalanced_sum / static_cast<double>(N);
    return out;
}

std::vector<std::string> Engine::effects() const {
    std::vector<std::string> out;
    out.push_back(fmt::format("periodic cubic box, edge {} (reduced)", m_box.edge()));
    for (int a = 0; a < m_ns; ++a)
        for (int b = a; b < m_ns; ++b) {
            const auto p = static_cast<std::size_t>(a * m_ns + b);
            if (!m_pairs.listed[p]) continue;
            std::string law = fmt::format("linear normal contact {}-{} (K_n = {} reduced)", m_config.species[a].name,
                                          m_config.species[b].name, m_kn[p]);
            if (m_gamma[p] > 0.0) law += fmt::format(", normal viscous damping gamma_n = {}", m_gamma[p]);
            if (m_shear && m_mu[p] > 0.0 && m_ks[p] > 0.0)
                law += fmt::format(", shear spring K_s = {} with Coulomb friction mu = {}", m_ks[p], m_mu[p]);
            out.push_back(law);
        }
    for (int a = 0; a < m_ns; ++a)
        for (int b = a; b < m_ns; ++b)
            if (!m_pairs.listed[static_cast<std::size_t>(a * m_ns + b)])
                out.push_back(fmt::format("no contact law {}-{}: such pairs are never listed", m_config.species[a].name,
                                          m_config.species[b].name));
    if (m_shear) out.push_back("rotational degrees of freedom and contact history (friction is on)");
    else out.push_back("no shear springs, contact history or rotations (frictionless)");
    if (m_config.local_damping > 0.0) out.push_back(fmt::format("local damping alpha = {}", m_config.local_damping));
    if (m_config.viscous_damping > 0.0)
        out.push_back(fmt::format("global viscous damping c = {} (reduced)", m_config.viscous_damping));
    out.push_back(fmt::format("central-difference integrator, time step {} reduced ({})", m_dt,
                              m_config.fixed_time_step > 0.0 ? "fixed by the scene"
                                                             : fmt::format("automatic, safety {}", m_config.safety)));
    out.push_back(m_kernel == ForceKernel::scalar
                      ? std::string(m_shear ? "scalar force loop (friction: shear springs are computed by the scalar loop only)"
                                            : "scalar force loop")
                      : fmt::format("{} force kernel, {} particles per vector (PACKLAB_KERNEL=scalar forces the "
                                    "scalar loop; the results are bit-identical)",
                                    force_kernel_name(m_kernel), m_kernel == ForceKernel::avx512 ? 8 : 4));
    out.push_back(fmt::format("full Verlet list, skin {} (reduced){}", m_config.skin,
                              m_config.sort_spatially ? ", particles sorted by cell at each rebuild" : ""));
    out.push_back(runs_parallel()
                      ? fmt::format("OpenMP loops on every thread ({} particles >= parallel_threshold {})",
                                    m_state.size(), m_config.parallel_threshold)
                      : fmt::format("one thread ({} particles < parallel_threshold {})", m_state.size(),
                                    m_config.parallel_threshold));
    return out;
}

}  // namespace packlab
