// A study's [[figure]]s as charts (issue 12; docs/studies.md): the curves and axes of each, from
// the points' aggregates over seeds (scalars) or from each run's results (a metric series), with
// the seeds' spread as error bars and the fitted curves. Drawing them is the front end's.
// Nothing here names a metric: what is plotted is the study file's to say.
#pragma once
#include <string>
#include <vector>

#include "packlab/render/chart.hpp"
#include "packlab/study.hpp"
#include "packlab/study_results.hpp"

namespace packlab::render {

struct StudyChart {
    std::vector<Curve> curves;
    ChartOptions options;
    // What the reader of the figure should know: points or runs left out and why, fits that could
    // not be drawn, series drawn run by run. Shown beside the figure and printed as warnings.
    std::vector<std::string> notes;
};

// The chart of one [[figure]].
// Scalars (x, y): one curve of points per value of `by` (ascending; colour k for the k-th), from
// study_curves over the points with runs that pass `where`, sorted by x; y_error is the sd over
// the seeds (sd/mean^2 with inverse_y). normalise = "max" divides each curve's y, y_error and fit
// by the curve's largest y. With `fit`, that fit's entry for the curve's group in `fits_json`
// (study.json's "fits" object) is drawn as a line on 200 x over the curve's x range: line
// (slope x + intercept), inverse_k_law (inv_k0 + a exp(beta x)); an a_extremes fit draws its
// a_max and a_min lines over the x range that also holds their intersection, and the
// intersection as a point. An entry with "error" is not drawn, and noted.
// Series ("METRIC/SERIES"): per point that passes `where` (colour k for the k-th), the series of
// each finished run (DIR/RUN/results.json and its CSVs) averaged over the seeds: each column's
// mean, and COLUMN_sd beside it (curves_for_series draws those as error bars); each per-run fit of
// the series with every parameter averaged over the seeds (its error: their sd; one seed: the
// run's own error). Where the seeds' x grids differ (the pore-size grid spans each run's own
// largest pore), each run is drawn on its own in the point's colour, only the first in the legend
// ("LEGEND, seed N", its fits with its own parameters), and this is noted.
// Axes: the series' own (chart_options_for_series).
// UserError (the figure's name in front) when no point has anything to draw.
StudyChart study_chart(const Study& study, const std::vector<PointSummary>& points, const std::string& fits_json,
                       const StudyFigureSpec& figure, const std::string& dir);

// The series of several runs averaged as above; `runs` all hold `series`, on the same x grid
// (UserError naming the run otherwise). One run is returned as it is, with zero _sd columns.
Result mean_series_result(const std::vector<Result>& runs, const std::string& series);

}  // namespace packlab::render
