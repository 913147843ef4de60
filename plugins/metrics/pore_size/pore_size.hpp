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

// Parameters: samples, seed, grid_points, grid_max, batches (see README.md).
Schema pore_size_schema();

class PoreSize : public Metric {
public:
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
