// A study's numbers: each finished run's scalars, their mean, standard deviation and count per
// point over the seeds, and study.json (docs/results.md names its stable keys).
#pragma once
#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "packlab/study.hpp"
#include "packlab/study_fits.hpp"

namespace packlab {

struct Aggregate {
    double mean = 0;
    double sd = 0;   // the sample standard deviation (n - 1 in the denominator); 0 when n == 1
    std::size_t n = 0;
};

// mean, sd and n of `values`; n == 0 gives {0, 0, 0}. NumericalError for a non-finite value.
Aggregate aggregate(const std::vector<double>& values);

// Every scalar of a finished run folder, by stable name: each results.json scalar as
// "METRIC.NAME" (e.g. "pore_size.a"), and the protocol's numeric result and timings from
// run.json as "PROTOCOL.NAME" (e.g. "vem.cn", "vem.wall_s"). UserError for an unreadable file.
std::map<std::string, double> run_scalars(const std::string& run_dir);

struct PointSummary {
    std::size_t point = 0;                  // index into Study::points
    std::vector<std::string> runs;          // the finished runs aggregated (folders, relative)
    std::vector<std::string> unfinished;    // the point's other runs (stopped, failed, missing)
    std::map<std::string, Aggregate> values;
};

// One summary per point, from the run folders under `dir` (the study's output folder).
std::vector<PointSummary> summarise_study(const Study& study, const std::string& dir);

// A swept key's value at a point as a number; nullopt when the point does not set it. UserError
// when its value is no number.
std::optional<double> swept_value(const SweepPoint& point, const std::string& key);

// The points with finished runs as curves of (x, y) grouped by the value of the swept key `by`
// (one group, 0, when `by` is ""; a point without `by` is in none): x is the point's value of the
// swept key `x`, or else the mean of the scalar `x`; y the mean, sd and n of the scalar `y`, or
// with inverse_y 1/mean and sd/mean^2 (first-order propagation of the seed spread). UserError
// naming the point when one lacks x or y; NumericalError for y = 0 with inverse_y. The fits and
// the figures both draw their points from here.
std::map<double, std::vector<StudyPoint>> study_curves(const Study& study, const std::vector<PointSummary>& points,
                                                       const std::string& x, const std::string& y,
                                                       const std::string& by, bool inverse_y);

// The study file's [[fit]]s over the points' means, as a JSON object's text: {NAME: [one entry
// per value of `by` (or one), each with the model's parameters, their errors, R^2, the points
// used and whether the fit was weighted]}; an a_extremes fit gives one object. A fit the data
// cannot support (too few points, a missing scalar) is an entry {"error": "..."}, also returned
// in `problems`, and does not stop the others. y = 1/k takes mean 1/mean(k) and sd sd(k)/mean(k)^2
// (first-order propagation of the seed spread).
std::string study_fits_json(const Study& study, const std::vector<PointSummary>& points,
                            std::vector<std::string>* problems = nullptr);

// A [[table]] as CSV: the rows key, n, then each column's mean and sd ("COLUMN", "COLUMN_sd"),
// one row per point with runs that passes `where`, sorted by the rows key. A scalar a point
// lacks is an empty cell. A column with a published value (the study's reference) at any row is
// followed by COLUMN_paper and COLUMN_vs_paper (compare_with_reference's verdict).
std::string study_table_csv(const Study& study, const std::vector<PointSummary>& points, const StudyTableSpec& table);

// study.json: {"study", "scene", "seeds", "keys", "points": [{"set", "runs", "unfinished", "n",
// "mean", "sd", and "reference" where the study's reference has values for the point}],
// "reference": {"file", "source"} when the study has one, "fits": FITS}. `fits_json` is a JSON object's text ("{}" when there are none).
std::string study_json(const Study& study, const std::vector<PointSummary>& points, const std::string& fits_json);

}  // namespace packlab
