// The one cell list of packlab: points of a periodic cubic box binned into n^3 equal cells by a
// counting sort, and the neighbour queries built on it (all pairs within a distance, the points
// near a given point). The engine's Verlet-list build, the coordination count and the pore-size
// metric's nearest-surface search use it; so can a metric plugin (docs/plugins.md).
//
// Cost: building is O(N + n^3); with cells at least as wide as the query distance, a pair query
// is O(N x points per 27 cells) and a point query O(points per 27 cells). The queries are const:
// any number of threads may run them at once on one grid.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "packlab/box.hpp"

namespace packlab {

struct CellGrid {
    int n = 1;             // cells per edge
    double inv_size = 0;   // cells per unit length
    std::vector<std::int32_t> start;      // n^3 + 1: the points of cell c are particles[start[c] .. start[c+1])
    std::vector<std::int32_t> particles;  // point indices in cell order (ascending within a cell)
    std::vector<std::int32_t> cell_of;    // the cell of each point
    std::vector<std::int32_t> fill;       // scratch of the counting sort

    // (Re)bins points 0 .. count-1 at (x[i], y[i], z[i]), each in [0, edge) of `box`, into cells
    // at least `min_cell_size` wide and at most `max_per_edge` per edge, reusing this grid's storage.
    void assign(const PeriodicBox& box, std::size_t count, const double* x, const double* y, const double* z,
                double min_cell_size, int max_per_edge);

    int coord(double v) const { return std::clamp(static_cast<int>(v * inv_size), 0, n - 1); }
    std::int32_t cell_index(int cx, int cy, int cz) const { return (cz * n + cy) * n + cx; }
    // The distinct cells within one cell of c, ascending (27; fewer when n < 3 makes images coincide).
    std::vector<std::int32_t> around(std::int32_t c) const;
};

// Spheres (or points: radius 0) in a periodic box, binned for neighbour queries within
// `max_reach` of a surface gap: cells are at least 2 r_max + max_reach wide.
class SphereGrid {
public:
    SphereGrid(const PeriodicBox& box, std::vector<double> x, std::vector<double> y, std::vector<double> z,
               std::vector<double> radius, double max_reach);

    std::size_t size() const { return m_x.size(); }
    const PeriodicBox& box() const { return m_box; }
    const CellGrid& grid() const { return m_grid; }

    // Every pair i != j (each once) whose centres are closer than r_i + r_j + gap (0 <= gap <=
    // max_reach), as f(i, j, dx, dy, dz, d) with (dx, dy, dz) the minimum image of x_i - x_j and d
    // its length. The order is fixed (cells ascending, then points ascending), so sums over the
    // pairs are reproducible.
    template <class F>
    void for_each_pair(double gap, F&& f) const;

    // Every sphere j whose centre is closer than `reach` (<= 2 r_max + max_reach) to the point p
    // (in [0, edge)), as f(j, d).
    template <class F>
    void for_each_near(double px, double py, double pz, double reach, F&& f) const;

private:
    PeriodicBox m_box;
    std::vector<double> m_x, m_y, m_z, m_r;
    CellGrid m_grid;
};

template <class F>
void SphereGrid::for_each_pair(double gap, F&& f) const {
    const int n = m_grid.n;
    const std::int32_t cells = n * n * n;
    for (std::int32_t c = 0; c < cells; ++c) {
        for (const std::int32_t other : m_grid.around(c)) {
            if (other < c) continue;  // each pair of cells once
            for (std::int32_t ka = m_grid.start[c]; ka < m_grid.start[c + 1]; ++ka)
                for (std::int32_t kb = m_grid.start[other]; kb < m_grid.start[other + 1]; ++kb) {
                    const std::int32_t a = m_grid.particles[ka], b = m_grid.particles[kb];
                    if (other == c && a >= b) continue;
                    const double dx = m_box.image(m_x[a] - m_x[b]), dy = m_box.image(m_y[a] - m_y[b]),
                                 dz = m_box.image(m_z[a] - m_z[b]);
                    const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
                    if (d < m_r[a] + m_r[b] + gap) f(a, b, dx, dy, dz, d);
                }
        }
    }
}

template <class F>
void SphereGrid::for_each_near(double px, double py, double pz, double reach, F&& f) const {
    const std::int32_t home = m_grid.cell_index(m_grid.coord(px), m_grid.coord(py), m_grid.coord(pz));
    for (const std::int32_t c : m_grid.around(home))
        for (std::int32_t k = m_grid.start[c]; k < m_grid.start[c + 1]; ++k) {
            const std::int32_t j = m_grid.particles[k];
            const double dx = m_box.image(px - m_x[j]), dy = m_box.image(py - m_y[j]), dz = m_box.image(pz - m_z[j]);
            const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
            if (d < reach) f(j, d);
        }
}

}  // namespace packlab
