// The Voronoi-volume measure of heterogeneity (METHOD.md s.4.3): periodic Voronoi or radical cells,
// free volumes V - 1.325 V_sphere, and the k of the k-gamma distribution of nu = V_f / mean(V_f).
#pragma once
#include "packlab/k_gamma.hpp"
#include "packlab/metric.hpp"
#include "packlab/schema.hpp"
#include "voronoi_cells.hpp"

namespace packlab::metrics {

// V_min = 1.325 V_sphere: the regular dodecahedron circumscribing the sphere (METHOD.md s.4.3).
constexpr double min_cell_over_sphere = 1.325;

class Voronoi : public Metric {
public:
    static constexpr const char* name = "voronoi";
    static constexpr const char* summary =
        "Voronoi volumes (METHOD.md s.4.3): periodic Voronoi cells (equal spheres) or radical/Laguerre cells "
        "(unequal spheres) from CGAL's periodic triangulations; free volume V_f = V - 1.325 V_sphere; "
        "nu = V_f / mean(V_f) over the cells with V_f > 0; k of the k-gamma distribution "
        "f(nu; k) = k^k / Gamma(k) nu^(k-1) exp(-k nu) (Aste and Di Matteo 2008) by a least-squares fit to the "
        "histogram, by moments and by maximum likelihood. Larger k = more homogeneous.";
    // bins, nu_max, tessellation (register_metric reads them from here).
    static void parameters(Schema& schema);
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
