// The density-fluctuation measure of heterogeneity (METHOD.md s.4.2): sigma/E of centre counts on
// cubic grids of n_c^3 cells, n_c = 2 .. n_c_max, and their sum I_df.
#pragma once
#include <cstdint>
#include <vector>

#include "packlab/metric.hpp"
#include "packlab/schema.hpp"

namespace packlab::metrics {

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
GridCounts count_grid(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& z,
                      double box_edge, int n_c);

// sigma/E expected of N independent uniform (Poisson) centres, in the root-mean-square sense:
// counts are multinomial with p = 1/n_c^3, so E[sum c^2] = N (1 - p) + N^2 p and
// E[(sigma/E)^2] = (n_c^3 - 1) / N exactly (METHOD.md s.4.1, last paragraph).
double poisson_sigma_over_e(int n_c, std::int64_t particles);

Schema density_fluctuation_schema();

class DensityFluctuation : public Metric {
public:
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
