// The Voronoi-volume measure of heterogeneity (METHOD.md s.4.3): periodic Voronoi or radical cells,
// free volumes V - 1.325 V_sphere, and the k of the k-gamma distribution of nu = V_f / mean(V_f).
#pragma once
#include "k_gamma.hpp"
#include "packlab/metric.hpp"
#include "packlab/schema.hpp"
#include "voronoi_cells.hpp"

namespace packlab::metrics {

// V_min = 1.325 V_sphere: the regular dodecahedron circumscribing the sphere (METHOD.md s.4.3).
constexpr double min_cell_over_sphere = 1.325;

Schema voronoi_schema();

class Voronoi : public Metric {
public:
    // bins >= 3; nu_max >= 0 (0 = automatic, the 99.9th percentile of nu).
    Voronoi(int bins, double nu_max, Tessellation tessellation);
    explicit Voronoi(const ParamSet& params);
    // NumericalError for a lattice (every free volume equal: k is infinite; the message gives the
    // volume-sum check, and cell_volumes() gives the volumes), for fewer than 3 cells with positive
    // free volume and for histograms with fewer than 3 non-empty bins.
    Result compute(const Frame& frame) const override;

private:
    int m_bins;
    double m_nu_max;
    Tessellation m_tessellation;
};

}  // namespace packlab::metrics
