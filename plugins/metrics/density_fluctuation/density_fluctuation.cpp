// Density fluctuations of centre counts on cubic grids (METHOD.md s.4.2), as the plugin
// packlab.density_fluctuation.
#include "density_fluctuation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "packlab/box.hpp"
#include "packlab/error.hpp"
#include "packlab/plugin.hpp"

namespace packlab::metrics {

namespace {

// 256^3 cells of 4 bytes is 64 MiB of counts and ~1e9 cell visits over all grids: the largest grid
// worth a dense array. The paper stops at 33.
constexpr int max_n_c = 256;

// A hand-built ParamSet bypasses the schema's range check: refuse values an int cannot hold
// before narrowing, so 2^32 + 5 is not read as 5.
int to_int(std::int64_t value, const char* name) {
    if (value < -1000000 || value > 1000000)
        throw UserError(fmt::format("density_fluctuation: '{}' = {} is out of range", name, value));
    return static_cast<int>(value);
}

}  // namespace

GridCounts count_grid(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& z,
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

double poisson_sigma_over_e(int n_c, std::int64_t particles) {
    const double cells = static_cast<double>(n_c) * n_c * n_c;
    return std::sqrt((cells - 1.0) / static_cast<double>(particles));
}

Schema density_fluctuation_schema() {
    Schema s("density_fluctuation",
             "Density fluctuations (METHOD.md s.4.2): the box is cut into n_c^3 equal cubic cells (grid origin at "
             "the box origin) for n_c = 2 .. n_c_max; sigma/E of the centre counts per cell (population standard "
             "deviation) against spacing L/n_c in units of d_S = 2 r_S, and I_df = sum over n_c of sigma/E.");
    s.add(integer_param("n_c_max", 33, "largest grid: cells per box edge (the paper uses 33)", 2, max_n_c));
    s.add(integer_param("species", -1, "count only this species' centres (0-based index); -1 = every particle", -1));
    return s;
}

DensityFluctuation::DensityFluctuation(int n_c_max, int species) : m_n_c_max(n_c_max), m_species(species) {
    if (n_c_max < 2 || n_c_max > max_n_c)
        throw UserError(fmt::format("density_fluctuation: 'n_c_max' = {} is out of range: allowed 2 <= n_c_max <= {}",
                                    n_c_max, max_n_c));
    if (species < -1)
        throw UserError(fmt::format("density_fluctuation: 'species' = {} is out of range: allowed species >= -1",
                                    species));
}

DensityFluctuation::DensityFluctuation(const ParamSet& params)
    : DensityFluctuation(to_int(params.integer("n_c_max"), "n_c_max"), to_int(params.integer("species"), "species")) {}

Result DensityFluctuation::compute(const Frame& frame) const {
    if (!(frame.reference_radius > 0) || !std::isfinite(frame.reference_radius))
        throw UserError(fmt::format("density_fluctuation: the reference radius r_S = {} is not a positive number",
                                    frame.reference_radius));
    std::vector<double> x, y, z;
    for (std::size_t i = 0; i < frame.size(); ++i)
        if (m_species < 0 || frame.species[i] == m_species) {
            x.push_back(frame.x[i]);
            y.push_back(frame.y[i]);
            z.push_back(frame.z[i]);
        }
    const std::int64_t n = static_cast<std::int64_t>(x.size());
    if (n < 2)
        throw UserError(fmt::format("density_fluctuation: {} has {} particle(s); density fluctuations need at least 2",
                                    m_species < 0 ? std::string("the packing") : fmt::format("species {}", m_species),
                                    n));

    const double d_s = 2.0 * frame.reference_radius;
    Result r;
    r.metric = "density_fluctuation";
    ResultSeries curve;
    curve.name = "fluctuations";
    curve.columns = {"n_c", "spacing_over_dS", "sigma_over_E", "poisson_sigma_over_E"};
    curve.doc = "per grid of n_c^3 cubic cells (origin at the box origin): spacing L/n_c in units of d_S = 2 r_S; "
                "sigma/E of the centre counts with the population standard deviation (divided by n_c^3); "
                "poisson_sigma_over_E = sqrt((n_c^3 - 1)/N), the root-mean-square value for N uniform random centres";
    double i_df = 0.0, i_df_poisson = 0.0, uninformative_sum = 0.0;
    int first_single = 0;
    for (int n_c = 2; n_c <= m_n_c_max; ++n_c) {
        const GridCounts g = count_grid(x, y, z, frame.box_edge, n_c);
        const double poisson = poisson_sigma_over_e(n_c, n);
        curve.rows.push_back({static_cast<double>(n_c), frame.box_edge / n_c / d_s, g.sigma_over_e, poisson});
        i_df += g.sigma_over_e;
        i_df_poisson += poisson;
        // With at most one centre per cell, sum c^2 = N and sigma/E = sqrt(n_c^3/N - 1) whatever the
        // arrangement: such a grid measures N, not structure. Finer grids stay that way for
        // non-overlapping spheres once the cell diagonal is below d, i.e. L/n_c < d/sqrt(3).
        if (g.max_count <= 1) {
            if (first_single == 0) first_single = n_c;
            uninformative_sum += g.sigma_over_e;
        }
    }
    if (!std::isfinite(i_df)) throw NumericalError("density_fluctuation: I_df is not finite");
    if (first_single != 0)
        r.warnings.push_back(fmt::format(
            "grids from n_c = {} (spacing {:.3g} d_S) on hold at most one centre per cell ({} of {} grids): their "
            "sigma/E = sqrt(n_c^3/N - 1) depends on N only, not on the arrangement, and they contribute {:.4g} of "
            "I_df = {:.4g}; consider a smaller n_c_max",
            first_single, frame.box_edge / first_single / d_s, m_n_c_max - first_single + 1, m_n_c_max - 1,
            uninformative_sum, i_df));

    r.scalars.push_back({"I_df", i_df, 0.0, "1",
                         "sum over n_c = 2 .. n_c_max of sigma/E (population std, grid origin at the box origin); "
                         "error 0: the counts are exact for this packing (no sampling). Compare with I_df_poisson"});
    r.scalars.push_back({"I_df_poisson", i_df_poisson, 0.0, "1",
                         "reference: sum over n_c of sqrt((n_c^3 - 1)/N), the root-mean-square sigma/E of N uniform "
                         "random (Poisson) centres, exact; an ensemble's mean I_df lies slightly below it (Jensen, "
                         "relative 1/(4(n_c^3 - 1)) per grid). I_df > I_df_poisson = more clustered than random"});
    r.scalars.push_back({"n_c_max", static_cast<double>(m_n_c_max), 0.0, "1", "largest grid (cells per box edge)"});
    r.scalars.push_back({"particles", static_cast<double>(n), 0.0, "1",
                         m_species < 0 ? std::string("centres counted: every particle")
                                       : fmt::format("centres counted: species {}", m_species)});
    r.series.push_back(std::move(curve));
    return r;
}

}  // namespace packlab::metrics

namespace {
void register_density_fluctuation(packlab::Registry& registry) {
    registry.add_metric("density_fluctuation", packlab::metrics::density_fluctuation_schema(),
                        [](const packlab::ParamSet& params) -> std::unique_ptr<packlab::Metric> {
                            return std::make_unique<packlab::metrics::DensityFluctuation>(params);
                        });
}
}  // namespace

PACKLAB_PLUGIN("packlab.density_fluctuation", "1.0.0",
               "density fluctuations: sigma/E of centre counts on cubic grids and their sum I_df",
               register_density_fluctuation)
