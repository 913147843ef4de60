// Exact distance from a point to the nearest sphere surface in a periodic box (overlapping and
// unequal spheres allowed): the cell list (cell_grid.hpp) searched shell by shell until the answer
// is proven minimal. What the pore-size metric samples; part of the plugin SDK. Construction is
// O(N); a query is O(spheres per cell) for typical packings (O(N) in the worst case, when the
// point is far from every surface). `distance` is const: threads may query one instance at once.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <vector>

#include "packlab/box.hpp"
#include "packlab/cell_grid.hpp"

namespace packlab {

// Signed surface distance of point p to sphere j: s_j(p) = |p - x_j| - r_j, with |.| the
// minimum-image distance, so s_j is the distance to the nearest periodic image of sphere j. The
// class returns min_j s_j(p): negative inside a sphere, the nearest-surface distance in the pore
// space (Torquato, Random Heterogeneous Materials, 2002, s.2.2: the pore-size variable).
//
// Why the search is exact. After the (2s+1)^3 block of cells around p's cell has been scanned,
// every sphere not yet looked at has its centre (every image of it) outside that block, so at
// least s h + delta from p, where h is the cell edge and delta is p's distance to the nearest face
// of its own cell; its surface is then at least s h + delta - r_max away. The search stops as soon
// as the best distance found is no larger than that bound. When the block would wrap onto itself
// (2s+1 > cells per edge) every sphere is scanned directly. The cell size only sets the cost.
//
// A few spheres much larger than the rest would force a large r_max into that bound (and many
// shells): up to kMaxLarge spheres with r > 2 * mean radius are kept apart and checked directly
// for every point, and r_max is that of the rest.
class NearestSurface {
public:
    static constexpr std::size_t kMaxLarge = 64;

    // Centres wrapped into [0, edge), radii >= 0, all in one length unit (any).
    NearestSurface(double edge, const std::vector<double>& x, const std::vector<double>& y,
                   const std::vector<double>& z, const std::vector<double>& radius)
        : m_box(edge) {
        const std::size_t n = x.size();
        if (y.size() != n || z.size() != n || radius.size() != n)
            throw std::logic_error("NearestSurface: coordinate and radius arrays differ in length");
        double mean_r = 0.0;
        for (double r : radius) mean_r += r;
        mean_r = n ? mean_r / static_cast<double>(n) : 0.0;
        std::vector<std::size_t> large;
        for (std::size_t i = 0; i < n; ++i)
            if (radius[i] > 2.0 * mean_r) large.push_back(i);
        if (large.size() > kMaxLarge) large.clear();  // not "a few": they all go into the cells
        std::vector<char> is_large(n, 0);
        for (std::size_t i : large) {
            is_large[i] = 1;
            m_large.push_back({x[i], y[i], z[i], radius[i]});
        }
        const std::size_t n_small = n - large.size();
        for (std::size_t i = 0; i < n; ++i)
            if (!is_large[i]) m_r_max = std::max(m_r_max, radius[i]);

        // Cell edge about 2 r_max, so that the 27 cells around a point usually settle it (bound >=
        // r_max + delta after shell 1), held between one and two mean spacings (1 to 8 spheres
        // per cell on average) so that the cell count neither explodes nor collapses.
        const double spacing = n_small ? std::cbrt(m_box.volume() / static_cast<double>(n_small)) : edge;
        const double target = std::clamp(2.0 * m_r_max, spacing, 2.0 * spacing);
        // The small spheres binned, then stored contiguously in cell order for the scan.
        std::vector<double> sx, sy, sz;
        std::vector<std::size_t> small;
        for (std::size_t i = 0; i < n; ++i)
            if (!is_large[i]) {
                small.push_back(i);
                sx.push_back(x[i]);
                sy.push_back(y[i]);
                sz.push_back(z[i]);
            }
        m_grid.assign(m_box, n_small, sx.data(), sy.data(), sz.data(), target, 1 << 20);
        m_cells = m_grid.n;
        m_cell_edge = edge / m_cells;
        m_spheres.resize(n_small);
        for (std::size_t k = 0; k < n_small; ++k) {
            const std::size_t i = small[static_cast<std::size_t>(m_grid.particles[k])];
            m_spheres[k] = {x[i], y[i], z[i], radius[i]};
        }
    }

    // min_j (|p - x_j| - r_j) over every sphere, exactly. With stop_inside, returns as soon as a
    // negative value is found: p is then inside a sphere and the value is negative but need not be
    // the minimum. p must lie in [0, edge)^3.
    double distance(double px, double py, double pz, bool stop_inside) const {
        double best = std::numeric_limits<double>::infinity();
        for (const Sphere& s : m_large) best = std::min(best, surface_distance(s, px, py, pz));
        if (stop_inside && best < 0.0) return best;

        const int cx = m_grid.coord(px), cy = m_grid.coord(py), cz = m_grid.coord(pz);
        auto face = [&](double p, int c) {
            const double lo = p - c * m_cell_edge, hi = (c + 1) * m_cell_edge - p;
            return std::max(0.0, std::min(lo, hi));
        };
        const double delta = std::min({face(px, cx), face(py, cy), face(pz, cz)});
        // Rounding in the bound is covered by a margin far below any distance that matters.
        const double margin = 1e-12 * m_box.edge();

        for (int s = 0;; ++s) {
            if (2 * s + 1 > m_cells) {  // the block would overlap itself: scan everything
                for (const Sphere& sp : m_spheres) best = std::min(best, surface_distance(sp, px, py, pz));
                return best;
            }
            for (int dx = -s; dx <= s; ++dx) {
                const int ix = wrap_cell(cx + dx);
                for (int dy = -s; dy <= s; ++dy) {
                    const int iy = wrap_cell(cy + dy);
                    const bool face_xy = (dx == -s || dx == s || dy == -s || dy == s);
                    const int step = face_xy ? 1 : 2 * s;  // inner columns: only their two end cells
                    for (int dz = -s; dz <= s; dz += step) {
                        const std::int32_t c = m_grid.cell_index(ix, iy, wrap_cell(cz + dz));
                        for (std::int32_t k = m_grid.start[c]; k < m_grid.start[c + 1]; ++k)
                            best = std::min(best, surface_distance(m_spheres[k], px, py, pz));
                    }
                }
            }
            if (stop_inside && best < 0.0) return best;
            if (best <= s * m_cell_edge + delta - m_r_max - margin) return best;
        }
    }

    // The same minimum by scanning every sphere: the reference the cell search must reproduce.
    double distance_brute_force(double px, double py, double pz) const {
        double best = std::numeric_limits<double>::infinity();
        for (const Sphere& s : m_large) best = std::min(best, surface_distance(s, px, py, pz));
        for (const Sphere& s : m_spheres) best = std::min(best, surface_distance(s, px, py, pz));
        return best;
    }

    int cells_per_edge() const { return m_cells; }
    std::size_t large_spheres() const { return m_large.size(); }

private:
    struct Sphere {
        double x, y, z, r;
    };

    double surface_distance(const Sphere& s, double px, double py, double pz) const {
        const double dx = m_box.image(px - s.x), dy = m_box.image(py - s.y), dz = m_box.image(pz - s.z);
        return std::sqrt(dx * dx + dy * dy + dz * dz) - s.r;
    }
    int wrap_cell(int c) const { return c < 0 ? c + m_cells : (c >= m_cells ? c - m_cells : c); }

    PeriodicBox m_box;
    CellGrid m_grid;
    int m_cells = 1;
    double m_cell_edge = 0.0;
    double m_r_max = 0.0;
    std::vector<Sphere> m_spheres;
    std::vector<Sphere> m_large;
};

}  // namespace packlab
