// Monte Carlo pore-size distribution (Torquato's exclusion probability), its erfc fit and
// batch-means errors (METHOD.md s.4.1); the plugin's entry point.
#include "pore_size.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <vector>

#include "packlab/erfc_fit.hpp"
#include "packlab/error.hpp"
#include "packlab/frame_units.hpp"
#include "packlab/nearest_surface.hpp"
#include "packlab/register_metric.hpp"
#include "packlab/random.hpp"

namespace packlab::metrics {

namespace {

// Samples per block: each block has its own Random stream seeded from (seed, block index), so the
// points do not depend on how blocks are shared among threads. Fixed, never derived from the
// thread count.
constexpr std::int64_t kBlockSize = 4096;
// Each batch needs this many pore points for its own fit (and so the total, times batches).
constexpr std::int64_t kMinPorePerBatch = 50;

// SplitMix64 finaliser (Steele, Lea and Flood, OOPSLA 2014): decorrelates the seeds of
// neighbouring blocks before they seed the Mersenne twister.
std::uint64_t splitmix64(std::uint64_t v) {
    v += 0x9e3779b97f4a7c15ULL;
    v = (v ^ (v >> 30)) * 0xbf58476d1ce4e5b9ULL;
    v = (v ^ (v >> 27)) * 0x94d049bb133111ebULL;
    return v ^ (v >> 31);
}

std::uint64_t block_seed(std::uint64_t seed, std::int64_t block) {
    return splitmix64(splitmix64(seed) ^ static_cast<std::uint64_t>(block));
}

void check_options(const PoreSizeOptions& o) {
    if (o.samples < 1) throw UserError(fmt::format("pore_size: samples = {} must be at least 1", o.samples));
    if (o.grid_points < 5 || o.grid_points > 100000)
        throw UserError(fmt::format("pore_size: grid_points = {} is out of range: allowed 5 <= grid_points <= 100000",
                                    o.grid_points));
    if (!(o.grid_max >= 0.0) || !std::isfinite(o.grid_max))
        throw UserError(fmt::format("pore_size: grid_max = {} must be >= 0 (0 = the largest pore distance found)",
                                    o.grid_max));
    if (o.batches < 2 || o.batches > 1000)
        throw UserError(fmt::format("pore_size: batches = {} is out of range: allowed 2 <= batches <= 1000", o.batches));
}

void check_frame(const Frame& f) {
    const std::size_t n = f.size();
    if (n == 0) throw UserError("pore_size: the frame has no particles");
    if (f.y.size() != n || f.z.size() != n || f.radius.size() != n)
        throw UserError("pore_size: the frame's coordinate and radius columns differ in length");
    if (!(f.box_edge > 0.0) || !std::isfinite(f.box_edge))
        throw UserError(fmt::format("pore_size: the box edge {} is not a positive number", f.box_edge));
    (void)FrameUnits(f, "pore_size");  // refuses an r_S that is no length
    for (std::size_t i = 0; i < n; ++i) {
        if (!(f.radius[i] >= 0.0) || !std::isfinite(f.radius[i]))
            throw UserError(fmt::format("pore_size: particle {} has radius {}", i, f.radius[i]));
        for (double c : {f.x[i], f.y[i], f.z[i]})
            if (!std::isfinite(c)) throw UserError(fmt::format("pore_size: particle {} has a coordinate {}", i, c));
    }
}

double sample_std(const std::vector<double>& v) {
    double mean = 0.0;
    for (double x : v) mean += x;
    mean /= static_cast<double>(v.size());
    double ss = 0.0;
    for (double x : v) ss += (x - mean) * (x - mean);
    return std::sqrt(ss / static_cast<double>(v.size() - 1));
}

constexpr const char* kWhich =
    "Torquato's pore size (distance from a random pore-space point to the nearest particle surface; "
    "Torquato, Lu and Rubinstein, Phys. Rev. A 41 (1990) 2059), NOT Gelb and Gubbins' (largest sphere in the "
    "pore space covering the point)";

}  // namespace

void PoreSize::parameters(Schema& s) {
    s.add(integer_param("samples", 1000000, "uniform random points in the box", 1, 1e9))
        .add(integer_param("seed", 1, "seed of the sample points (any thread count gives the same result)", 0))
        .add(integer_param("grid_points", 50, "points of the P(r_P > r) grid, uniform in r from 0 to grid_max", 5,
                           100000))
        .add(real_param("grid_max", 0.0, "r_S",
                        "end of the fit grid in units of r_S; 0 = the largest pore distance found (keep it fixed "
                        "across a study to compare a)",
                        0.0))
        .add(integer_param("batches", 20, "independent batches of the samples for the Monte Carlo errors of a and b",
                           2, 1000));
}

PoreSize::PoreSize(PoreSizeOptions options) : m_options(options) { check_options(m_options); }

PoreSize::PoreSize(const ParamSet& params)
    : PoreSize([&] {
          PoreSizeOptions o;
          o.samples = params.integer("samples");
          const std::int64_t seed = params.integer("seed");
          if (seed < 0) throw UserError(fmt::format("pore_size: seed = {} must be >= 0", seed));
          o.seed = static_cast<std::uint64_t>(seed);
          const std::int64_t g = params.integer("grid_points"), b = params.integer("batches");
          // Range-check before narrowing to int (check_options repeats the exact bounds).
          o.grid_points = static_cast<int>(std::clamp<std::int64_t>(g, 0, 1 << 30));
          o.batches = static_cast<int>(std::clamp<std::int64_t>(b, 0, 1 << 30));
          o.grid_max = params.real("grid_max");
          return o;
      }()) {}

Result PoreSize::compute(const Frame& frame) const {
    check_frame(frame);
    const PoreSizeOptions& o = m_options;

    // Work in units of r_S: distances come out as r / r_S directly.
    const FrameUnits units(frame, name);
    const double edge = units.to_r_s(frame.box_edge);
    const std::size_t n = frame.size();
    std::vector<double> x(n), y(n), z(n), r(n);
    const PeriodicBox box(edge);
    for (std::size_t i = 0; i < n; ++i) {
        // wrap: a frame built by hand may hold unwrapped centres, and dividing by r_S can round a
        // coordinate just below L up to L.
        x[i] = box.wrap(units.to_r_s(frame.x[i]));
        y[i] = box.wrap(units.to_r_s(frame.y[i]));
        z[i] = box.wrap(units.to_r_s(frame.z[i]));
        r[i] = units.to_r_s(frame.radius[i]);
    }
    const NearestSurface surface(edge, x, y, z, r);

    // Sample. Sample i belongs to batch floor(i * batches / samples): contiguous, independent runs.
    const std::int64_t samples = o.samples;
    const std::int64_t n_blocks = (samples + kBlockSize - 1) / kBlockSize;
    std::vector<std::vector<double>> block_distance(static_cast<std::size_t>(n_blocks));
    std::vector<std::vector<std::uint16_t>> block_batch(static_cast<std::size_t>(n_blocks));
#pragma omp parallel for schedule(dynamic, 1)
    for (std::int64_t k = 0; k < n_blocks; ++k) {
        Random rng(block_seed(o.seed, k));
        const std::int64_t first = k * kBlockSize, last = std::min(samples, first + kBlockSize);
        auto& dist = block_distance[static_cast<std::size_t>(k)];
        auto& bat = block_batch[static_cast<std::size_t>(k)];
        dist.reserve(static_cast<std::size_t>(last - first));
        bat.reserve(static_cast<std::size_t>(last - first));
        for (std::int64_t i = first; i < last; ++i) {
            // edge * u with u < 1 can still round up to edge; wrap_near folds that back to 0.
            const double px = box.wrap_near(edge * rng.uniform());
            const double py = box.wrap_near(edge * rng.uniform());
            const double pz = box.wrap_near(edge * rng.uniform());
            const double d = surface.distance(px, py, pz, true);
            if (d > 0.0) {  // outside every sphere: the pore space
                dist.push_back(d);
                bat.push_back(static_cast<std::uint16_t>(i * o.batches / samples));  // < 1e12: no overflow
            }
        }
    }

    // Gather in block order (deterministic).
    const int n_batches = o.batches;
    std::int64_t n_pore = 0;
    std::vector<std::int64_t> batch_pore(static_cast<std::size_t>(n_batches), 0);
    double d_max = 0.0, sum = 0.0;
    for (std::size_t k = 0; k < block_distance.size(); ++k) {
        for (std::size_t j = 0; j < block_distance[k].size(); ++j) {
            const double d = block_distance[k][j];
            d_max = std::max(d_max, d);
            sum += d;
            ++batch_pore[block_batch[k][j]];
        }
        n_pore += static_cast<std::int64_t>(block_distance[k].size());
    }
    if (n_pore == 0)
        throw NumericalError(fmt::format(
            "pore_size: none of the {} sample points fell in the pore space (outside every particle): the particles "
            "fill the box (pore fraction below ~1/{}), so there is no pore-size distribution",
            samples, samples));
    const std::int64_t min_batch = *std::min_element(batch_pore.begin(), batch_pore.end());
    if (min_batch < kMinPorePerBatch)
        throw NumericalError(fmt::format(
            "pore_size: only {} of {} sample points fell in the pore space (pore fraction {:.3g}), the smallest of the "
            "{} batches has {}; the erfc fit and its batch-means error need at least {} pore points per batch: raise "
            "samples (or lower batches)",
            n_pore, samples, static_cast<double>(n_pore) / static_cast<double>(samples), n_batches, min_batch, kMinPorePerBatch));

    const double mean = sum / static_cast<double>(n_pore);
    double ss = 0.0;
    for (const auto& dist : block_distance)
        for (double d : dist) ss += (d - mean) * (d - mean);
    const double mean_error = n_pore > 1 ? std::sqrt(ss / static_cast<double>(n_pore - 1) / static_cast<double>(n_pore)) : 0.0;

    // The grid: uniform in r from 0 to grid_max (or the largest pore distance), grid_points points.
    const int g = o.grid_points;
    const double r_end = o.grid_max > 0.0 ? o.grid_max : d_max;
    std::vector<double> grid(static_cast<std::size_t>(g));
    for (int k = 0; k < g; ++k) grid[k] = r_end * k / (g - 1);
    grid[g - 1] = r_end;

    // Histogram per batch of j(d) = number of grid points below d; then #(d > r_k) = sum over j > k.
    std::vector<std::vector<std::int64_t>> counts(static_cast<std::size_t>(n_batches),
                                                  std::vector<std::int64_t>(static_cast<std::size_t>(g) + 1, 0));
    for (std::size_t k = 0; k < block_distance.size(); ++k)
        for (std::size_t j = 0; j < block_distance[k].size(); ++j) {
            const double d = block_distance[k][j];
            const auto below = std::lower_bound(grid.begin(), grid.end(), d) - grid.begin();
            ++counts[block_batch[k][j]][static_cast<std::size_t>(below)];
        }
    auto exceedance = [&](const std::vector<std::int64_t>& c) {
        std::vector<std::int64_t> e(static_cast<std::size_t>(g), 0);
        std::int64_t above = 0;
        for (int k = g - 1; k >= 0; --k) {
            above += c[static_cast<std::size_t>(k) + 1];
            e[static_cast<std::size_t>(k)] = above;
        }
        return e;
    };
    std::vector<std::int64_t> total(static_cast<std::size_t>(g) + 1, 0);
    for (const auto& c : counts)
        for (std::size_t j = 0; j < c.size(); ++j) total[j] += c[j];
    const std::vector<std::int64_t> exceed = exceedance(total);
    std::vector<double> p(static_cast<std::size_t>(g)), p_error(static_cast<std::size_t>(g));
    for (int k = 0; k < g; ++k) {
        p[k] = static_cast<double>(exceed[k]) / static_cast<double>(n_pore);
        p_error[k] = std::sqrt(p[k] * (1.0 - p[k]) / static_cast<double>(n_pore));
    }

    // The fit on all samples; for a half-Gaussian (b = 0) the mean distance is a sqrt(2 / pi).
    const ErfcFit fit = fit_erfc_exclusion(grid, p, mean * std::sqrt(M_PI / 2.0), 0.0, "pore_size erfc fit");

    // Batch means: the same fit on each batch's own curve (same grid); the spread of the batch
    // values over sqrt(batches) is the Monte Carlo standard error of the all-sample value.
    std::vector<double> batch_a, batch_b;
    for (int b = 0; b < n_batches; ++b) {
        const std::vector<std::int64_t> e = exceedance(counts[static_cast<std::size_t>(b)]);
        std::vector<double> pb(static_cast<std::size_t>(g));
        for (int k = 0; k < g; ++k) pb[k] = static_cast<double>(e[k]) / static_cast<double>(batch_pore[b]);
        const ErfcFit fb = fit_erfc_exclusion(grid, pb, fit.a, fit.b,
                                              fmt::format("pore_size erfc fit of batch {} of {}", b + 1, n_batches));
        batch_a.push_back(fb.a);
        batch_b.push_back(fb.b);
    }
    const double a_error = sample_std(batch_a) / std::sqrt(static_cast<double>(n_batches));
    const double b_error = sample_std(batch_b) / std::sqrt(static_cast<double>(n_batches));

    const double pore_fraction = static_cast<double>(n_pore) / static_cast<double>(samples);
    const double pore_fraction_error = std::sqrt(pore_fraction * (1.0 - pore_fraction) / static_cast<double>(samples));
    const std::string grid_text =
        o.grid_max > 0.0
            ? fmt::format("{} points uniform in r / r_S from 0 to grid_max = {:.6g}", g, r_end)
            : fmt::format("{} points uniform in r / r_S from 0 to the largest pore distance found, {:.6g}", g, r_end);
    const std::string mc_error_text = fmt::format(
        "error: Monte Carlo standard error by batch means (the {} samples split into {} contiguous batches, each "
        "fitted on the same grid; error = sample std of the batch values / sqrt({})); falls as 1/sqrt(samples)",
        samples, n_batches, n_batches);

    Result res;
    res.metric = name;
    res.scalars.push_back({"a", fit.a, a_error, "r_S",
                           fmt::format("width of the erfc fit {} to P(r_P > r) on {}; {}; the least-squares covariance "
                                       "error ({:.3g}) ignores the correlation of the cumulative curve's points and is "
                                       "not reported. Pore size: {}",
                                       erfc_exclusion_formula, grid_text, mc_error_text, fit.a_fit_error, kWhich)});
    res.scalars.push_back({"b", fit.b, b_error, "r_S",
                           fmt::format("offset of the erfc fit {}; {}; (least-squares covariance error {:.3g}, not "
                                       "reported)",
                                       erfc_exclusion_formula, mc_error_text, fit.b_fit_error)});
    res.scalars.push_back({"r2", fit.r2, 0.0, "1",
                           "R^2 = 1 - SS_res / SS_tot of the erfc fit on the grid (error not estimated)"});
    res.scalars.push_back({"pore_fraction", pore_fraction, pore_fraction_error, "1",
                           "fraction of the sample points outside every particle; error: binomial "
                           "sqrt(p (1 - p) / samples)"});
    res.scalars.push_back({"mean_pore_radius", mean, mean_error, "r_S",
                           fmt::format("mean distance from a pore-space point to the nearest particle surface, over "
                                       "the pore samples; error: standard error of the mean (sample std / sqrt(n)). Pore size: {}",
                                       kWhich)});
    res.scalars.push_back({"samples", static_cast<double>(samples), 0.0, "1", "sample points drawn (exact)"});
    res.scalars.push_back({"pore_samples", static_cast<double>(n_pore), 0.0, "1",
                           "sample points in the pore space, over which P(r_P > r) is taken (exact)"});

    ResultSeries series;
    series.name = "exclusion_probability";
    series.columns = {"r_over_rS", "P", "P_error"};
    for (int k = 0; k < g; ++k) series.rows.push_back({grid[k], p[k], p_error[k]});
    series.doc = fmt::format("P(r_P > r): fraction of the {} pore-space sample points whose nearest particle surface "
                             "is farther than r, on {}; P_error: binomial sqrt(P (1 - P) / pore_samples) (0 where P "
                             "is 0 or 1). {}",
                             n_pore, grid_text, kWhich);
    series.plot.x = "r_over_rS";
    // Error bars: P_error by the naming convention (a study's mean over seeds has P_sd, its spread).
    series.plot.y = {{"P", "", /*points*/ true, /*line*/ false, /*right_axis*/ false, /*error*/ ""}};
    series.plot.title = "Pore-size distribution";
    series.plot.x_label = "r / r_S";
    series.plot.y_label = "P(r_P > r)";
    series.plot.headline = true;
    res.series.push_back(std::move(series));

    ResultFit f;
    f.name = "erfc";
    f.series = "exclusion_probability";
    f.x_column = "r_over_rS";
    f.y_column = "P";
    f.model = erfc_exclusion_model_text;
    f.parameter_names = {"a", "b"};
    f.parameters = {fit.a, fit.b};
    f.errors = {a_error, b_error};
    f.r2 = fit.r2;
    for (double xv : grid) f.curve.push_back(erfc_exclusion_model(xv, fit.a, fit.b));
    res.fits.push_back(std::move(f));

    if (fit.r2 < 0.9)
        res.warnings.push_back(fmt::format("pore_size: the erfc model fits P(r_P > r) poorly (R^2 = {:.3g}); a and b "
                                           "describe the curve only roughly",
                                           fit.r2));
    if (o.grid_max > 0.0 && o.grid_max < d_max)
        res.warnings.push_back(fmt::format("pore_size: grid_max = {:.4g} r_S is below the largest pore distance found "
                                           "({:.4g} r_S): the tail beyond it is not fitted",
                                           o.grid_max, d_max));
    return res;
}

}  // namespace packlab::metrics

PACKLAB_METRIC_PLUGIN(packlab::metrics::PoreSize, "packlab.pore_size", "1.0.0",
                      "pore-size distribution (Torquato's exclusion probability) by Monte Carlo, with the erfc fit")
