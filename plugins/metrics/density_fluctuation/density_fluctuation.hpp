// The density-fluctuation measure of heterogeneity (METHOD.md s.4.2): sigma/E of centre counts on
// cubic grids of n_c^3 cells, n_c = 2 .. n_c_max, and their sum I_df.
#pragma once
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "packlab/box.hpp"
#include "packlab/error.hpp"
#include "packlab/metric.hpp"
#include "packlab/schema.hpp"

namespace packlab::metrics {

// 256^3 cells of 4 bytes is 64 MiB of counts and ~1e9 cell visits over all grids: the largest grid
// worth a dense array. The paper stops at 33.
constexpr int max_n_c = 256;

// The counts of one grid, reduced to what the measure needs.
struct GridCounts {
    int n_c = 0;
    std::int64_t cells = 0;        // n_c^3
    std::int64_t particles = 0;    // centres counted, N
    std::int64_t max_count = 0;    // the fullest cell
    double sigma_over_e = 0;       // population standard deviation of the counts over their mean
};

// Counts the centres (x[k], y[k], z[k]) of a periodic box [0, L)^3 on the grid of n_c^3 equal cubic
// cells whose origin is the box origin: cell (i, j, k) = [i, i+1) x [j, j+1) x [k, k+1) times L/n_c.
// Coordinates outside [0, L) are wrapped first. sigma is the POPULATION standard deviation (divided
// by the number of cells n_c^3, not n_c^3 - 1), and E = N / n_c^3, so
//   sigma/E = sqrt(n_c^3 * sum_cells c^2 / N^2 - 1),
// evaluated in exact integer arithmetic (a perfectly even grid gives exactly 0).
// Throws UserError for n_c < 1, no centres, L <= 0 or a non-finite coordinate.
// Inline (as is poisson_sigma_over_e) so that tests can call it without linking the plugin module.
inline GridCounts count_grid(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& z,
                             double box_edge, int n_c) {
    if (n_c < 1 || n_c > max_n_c)
        throw UserError(fmt::format("density_fluctuation: grid n_c = {} is out of range 1 .. {}", n_c, max_n_c));
    if (!(box_edge > 0) || !std::isfinite(box_edge))
        throw UserError(fmt::format("density_fluctuation: the box edge {} is not a positive number", box_edge));
    if (x.empty()) throw UserError("density_fluctuation: no particle centres to count");
    const PeriodicBox box(box_edge);
    const std::int64_t n = n_c;
    const double scale = static_cast<double>(n_c) / box_edge;
    // Cell of a wrapped coordinate: floor(x n_c / L); x just below L can round up to n_c, which is
    // the last cell (the grid is half-open, [0, L) in n_c pieces).
    auto cell = [&](double v) {
        return std::min<std::int64_t>(static_cast<std::int64_t>(box.wrap(v) * scale), n - 1);
    };
    std::vector<std::uint32_t> counts(static_cast<std::size_t>(n * n * n), 0);
    for (std::size_t k = 0; k < x.size(); ++k) {
        if (!std::isfinite(x[k]) || !std::isfinite(y[k]) || !std::isfinite(z[k]))
            throw UserError(fmt::format("density_fluctuation: particle {} has a non-finite centre ({}, {}, {})", k,
                                        x[k], y[k], z[k]));
        ++counts[static_cast<std::size_t>((cell(z[k]) * n + cell(y[k])) * n + cell(x[k]))];
    }
    GridCounts g;
    g.n_c = n_c;
    g.cells = n * n * n;
    g.particles = static_cast<std::int64_t>(x.size());
    std::uint64_t sum_sq = 0;
    for (std::uint32_t c : counts) {
        sum_sq += static_cast<std::uint64_t>(c) * c;
        g.max_count = std::max<std::int64_t>(g.max_count, c);
    }
    // Population variance over M = n_c^3 cells with mean E = N/M:
    //   sigma^2 = sum c^2 / M - E^2, so (sigma/E)^2 = (M sum c^2 - N^2) / N^2.
    // The numerator is an exact integer (>= 0 by Cauchy-Schwarz); 128 bits hold it for any N and
    // M that fit in memory, so an even grid gives exactly 0, not a rounding residue.
    __extension__ typedef unsigned __int128 u128;
    const u128 numerator = static_cast<u128>(g.cells) * sum_sq -
                           static_cast<u128>(g.particles) * static_cast<u128>(g.particles);
    g.sigma_over_e = static_cast<double>(std::sqrt(static_cast<long double>(numerator)) /
                                         static_cast<long double>(g.particles));
    return g;
}

// sigma/E expected of N independent uniform (Poisson) centres, in the root-mean-square sense:
// counts are multinomial with p = 1/n_c^3, so E[sum c^2] = N (1 - p) + N^2 p and
// E[(sigma/E)^2] = (n_c^3 - 1) / N exactly (METHOD.md s.4.1, last paragraph).
inline double poisson_sigma_over_e(int n_c, std::int64_t particles) {
    const double cells = static_cast<double>(n_c) * n_c * n_c;
    return std::sqrt((cells - 1.0) / static_cast<double>(particles));
}

class DensityFluctuation : public Metric {
public:
    static constexpr const char* name = "density_fluctuation";
    static constexpr const char* summary =
        "Density fluctuations (METHOD.md s.4.2): the box is cut into n_c^3 equal cubic cells (grid origin at "
        "the box origin) for n_c = 2 .. n_c_max; sigma/E of the centre counts per cell (population standard "
        "deviation) against spacing L/n_c in units of d_S = 2 r_S, and I_df = sum over n_c of sigma/E.";
    // n_c_max, species (register_metric reads them from here).
    static void parameters(Schema& schema);
    // n_c_max >= 2; species = -1 counts every particle, else only that species' centres.
    DensityFluctuation(int n_c_max, int species);
    explicit DensityFluctuation(const ParamSet& params);
    Result compute(const Frame& frame) const override;

    int n_c_max() const { return m_n_c_max; }
    int species() const { return m_species; }

private:
    int m_n_c_max;
    int m_species;
};

}  // namespace packlab::metrics
