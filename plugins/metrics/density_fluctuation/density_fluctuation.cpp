// Density fluctuations of centre counts on cubic grids (METHOD.md s.4.2), as the plugin
// packlab.density_fluctuation.
#include "density_fluctuation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <vector>

#include "packlab/box.hpp"
#include "packlab/error.hpp"
#include "packlab/frame_units.hpp"
#include "packlab/register_metric.hpp"

namespace packlab::metrics {

namespace {

// A hand-built ParamSet bypasses the schema's range check: refuse values an int cannot hold
// before narrowing, so 2^32 + 5 is not read as 5.
int to_int(std::int64_t value, const char* name) {
    if (value < -1000000 || value > 1000000)
        throw UserError(fmt::format("density_fluctuation: '{}' = {} is out of range", name, value));
    return static_cast<int>(value);
}

}  // namespace

void DensityFluctuation::parameters(Schema& s) {
    s.add(integer_param("n_c_max", 33, "largest grid: cells per box edge (the paper uses 33)", 2, max_n_c));
    s.add(integer_param("species", -1, "count only this species' centres (0-based index); -1 = every particle", -1));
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
    const FrameUnits units(frame, name);
    std::vector<double> x, y, z;
    for (std::size_t i = 0; i < frame.size(); ++i)
        if (m_species < 0 || frame.species[i] == m_species) {
            x.push_back(frame.x[i]);
            y.push_back(frame.y[i]);
            z.push_back(frame.z[i]);
        }
    const std::int64_t n = static_cast<std::int64_t>(x.size());
    if (n < 2)
        throw UserError(fmt::format("{} has {} particle(s); density fluctuations need at least 2",
                                    m_species < 0 ? std::string("the packing") : fmt::format("species {}", m_species),
                                    n));

    const double d_s = units.d_s();
    Result r;
    r.metric = name;
    ResultSeries curve;
    curve.name = "fluctuations";
    curve.columns = {"n_c", "spacing_over_dS", "sigma_over_E", "poisson_sigma_over_E"};
    curve.doc = "per grid of n_c^3 cubic cells (origin at the box origin): spacing L/n_c in units of d_S = 2 r_S; "
                "sigma/E of the centre counts with the population standard deviation (divided by n_c^3); "
                "poisson_sigma_over_E = sqrt((n_c^3 - 1)/N), the root-mean-square value for N uniform random centres";
    double i_df = 0.0, i_df_poisson = 0.0, blind_sum = 0.0;
    int first_blind = 0;
    // The grids are independent, each a pass over every centre: counted in parallel, one grid per
    // iteration, then summed in n_c order below, so I_df has the same bits on any thread count.
    const int n_grids = m_n_c_max - 1;
    std::vector<GridCounts> grids(static_cast<std::size_t>(n_grids));
    std::vector<std::exception_ptr> failures(static_cast<std::size_t>(n_grids));  // no throw leaves a parallel loop
#pragma omp parallel for schedule(dynamic, 1)
    for (int k = 0; k < n_grids; ++k) {
        try {
            grids[static_cast<std::size_t>(k)] = count_grid(x, y, z, frame.box_edge, k + 2);
        } catch (...) {
            failures[static_cast<std::size_t>(k)] = std::current_exception();
        }
    }
    for (const auto& f : failures)  // the smallest grid's error, whatever the threads' order
        if (f) std::rethrow_exception(f);
    for (int n_c = 2; n_c <= m_n_c_max; ++n_c) {
        const GridCounts& g = grids[static_cast<std::size_t>(n_c - 2)];
        const double poisson = poisson_sigma_over_e(n_c, n);
        const double spacing = frame.box_edge / n_c;
        curve.rows.push_back({static_cast<double>(n_c), units.to_d_s(spacing), g.sigma_over_e, poisson});
        i_df += g.sigma_over_e;
        i_df_poisson += poisson;
        // A cell whose diagonal sqrt(3) L/n_c is shorter than d_S holds at most one centre of
        // spheres that do not overlap, so sum c^2 = N and sigma/E = sqrt(n_c^3/N - 1) for every such
        // packing: the grid adds a constant fixed by N, not by the structure.
        if (std::sqrt(3.0) * spacing < d_s) {
            if (first_blind == 0) first_blind = n_c;
            blind_sum += g.sigma_over_e;
        }
    }
    if (!std::isfinite(i_df)) throw NumericalError("density_fluctuation: I_df is not finite");
    if (first_blind != 0)
        r.warnings.push_back(fmt::format(
            "grids n_c = {} .. {} have cells whose diagonal is shorter than d_S: without overlaps each holds at most "
            "one centre, so their sigma/E = sqrt(n_c^3/N - 1) is the same for every packing of N spheres; they add "
            "{:.4g} to I_df = {:.4g} (consider n_c_max < {})",
            first_blind, m_n_c_max, blind_sum, i_df, first_blind));
    // Fewer than one centre per ten cells: the finest grids measure counting (shot) noise, which
    // grows like sqrt(n_c^3/N) and outweighs the structural part of I_df; I_df of packings with
    // different N are then not comparable (I_df / I_df_poisson is a fairer comparison).
    const double cells_max = std::pow(static_cast<double>(m_n_c_max), 3);
    if (cells_max > 10.0 * static_cast<double>(n))
        r.warnings.push_back(fmt::format(
            "the finest grid has {:.0f} cells for {} centres (more than 10 per centre): the largest n_c measure "
            "counting noise ~ sqrt(n_c^3/N) more than structure; compare I_df with I_df_poisson = {:.4g} or use a "
            "smaller n_c_max",
            cells_max, n, i_df_poisson));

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
    // Both axes log: sigma/E of a Poisson packing falls as a power of the spacing, a straight line.
    curve.plot.x = "spacing_over_dS";
    curve.plot.y = {{"sigma_over_E", "", /*points*/ true, /*line*/ false, /*right_axis*/ false, ""},
                    {"poisson_sigma_over_E", "Poisson", /*points*/ false, /*line*/ true, /*right_axis*/ false, ""}};
    curve.plot.log_x = curve.plot.log_y = true;
    curve.plot.title = "Density fluctuations";
    curve.plot.x_label = "grid spacing / d_S";
    curve.plot.y_label = "sigma / E";
    curve.plot.headline = true;
    r.series.push_back(std::move(curve));
    return r;
}

}  // namespace packlab::metrics

PACKLAB_METRIC_PLUGIN(packlab::metrics::DensityFluctuation, "packlab.density_fluctuation", "1.0.0",
                      "density fluctuations: sigma/E of centre counts on cubic grids and their sum I_df")
