// The cell list (cell_grid.hpp): binning by a counting sort, and the sphere grid's set-up.
#include "packlab/cell_grid.hpp"

#include <stdexcept>

namespace packlab {

void CellGrid::assign(const PeriodicBox& box, std::size_t count, const double* x, const double* y, const double* z,
                      double min_cell_size, int max_per_edge) {
    const double L = box.edge();
    n = min_cell_size > 0 ? static_cast<int>(std::min(std::floor(L / min_cell_size), 1e6)) : max_per_edge;
    n = std::max(1, std::min(n, max_per_edge));
    inv_size = n / L;
    const std::size_t ncell = static_cast<std::size_t>(n) * n * n;
    cell_of.resize(count);
    start.assign(ncell + 1, 0);
    for (std::size_t i = 0; i < count; ++i) {
        const std::int32_t c = cell_index(coord(x[i]), coord(y[i]), coord(z[i]));
        cell_of[i] = c;
        ++start[c + 1];
    }
    for (std::size_t c = 0; c < ncell; ++c) start[c + 1] += start[c];
    particles.resize(count);
    fill.assign(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < count; ++i) particles[fill[cell_of[i]]++] = static_cast<std::int32_t>(i);
}

std::vector<std::int32_t> CellGrid::around(std::int32_t c) const {
    const int cx = c % n, cy = (c / n) % n, cz = c / (n * n);
    std::vector<std::int32_t> out;
    out.reserve(27);
    for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx)
                out.push_back(cell_index((cx + dx + n) % n, (cy + dy + n) % n, (cz + dz + n) % n));
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

SphereGrid::SphereGrid(const PeriodicBox& box, std::vector<double> x, std::vector<double> y, std::vector<double> z,
                       std::vector<double> radius, double max_reach)
    : m_box(box), m_x(std::move(x)), m_y(std::move(y)), m_z(std::move(z)), m_r(std::move(radius)) {
    const std::size_t count = m_x.size();
    if (m_y.size() != count || m_z.size() != count || m_r.size() != count)
        throw std::logic_error("SphereGrid: coordinate and radius arrays differ in length");
    if (!(max_reach >= 0)) throw std::logic_error("SphereGrid: max_reach must be >= 0");
    double r_max = 0.0;
    for (double r : m_r) r_max = std::max(r_max, r);
    // Cells as wide as the longest pair distance a query may ask for; at most 256 per edge.
    m_grid.assign(m_box, count, m_x.data(), m_y.data(), m_z.data(), 2.0 * r_max + max_reach, 256);
}

}  // namespace packlab
