// The pore_size metric: Torquato's pore-size distribution (exclusion probability) by Monte Carlo,
// with the erfc fit of METHOD.md s.4.1 and batch-means Monte Carlo errors.
#pragma once
#include <cstdint>

#include "packlab/metric.hpp"
#include "packlab/schema.hpp"

namespace packlab::metrics {

struct PoreSizeOptions {
    std::int64_t samples = 1000000;  // uniform random points in the box
    std::uint64_t seed = 1;
    int grid_points = 50;            // points of the P(r_P > r) grid, r = 0 included
    double grid_max = 0.0;           // grid end in r_S; 0 = the largest pore distance found
    int batches = 20;                // independent batches for the Monte Carlo errors of a and b
};

class PoreSize : public Metric {
public:
    static constexpr const char* name = "pore_size";
    static constexpr const char* summary =
        "Pore-size distribution by Monte Carlo: P(r_P > r), the fraction of random pore-space points whose "
        "nearest particle surface is farther than r (Torquato's nearest-surface pore size, not Gelb-Gubbins), "
        "fitted with 1 - erf((r/r_S - b)/(a sqrt 2)); Monte Carlo errors of a and b by batch means";
    // samples, seed, grid_points, grid_max, batches (see README.md; register_metric reads them here).
    static void parameters(Schema& schema);
    explicit PoreSize(const ParamSet& params);
    // Throws UserError for options outside the schema's ranges.
    explicit PoreSize(PoreSizeOptions options);
    // Scalars a, b, r2, pore_fraction, mean_pore_radius, samples, pore_samples; series
    // exclusion_probability (r_over_rS, P, P_error); fit erfc. Identical for a given seed with any
    // number of OpenMP threads.
    Result compute(const Frame& frame) const override;

private:
    PoreSizeOptions m_options;
};

}  // namespace packlab::metrics
