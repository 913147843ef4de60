// Charts from Result series: points for the data, lines for fits, several runs on one chart.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "packlab/metric.hpp"

class vtkContextView;

namespace packlab::render {

struct Curve {
    std::string label;       // legend entry ("" = not in the legend)
    std::vector<double> x, y;
    // One standard deviation per point, drawn as a vertical bar y -+ y_error with short caps in
    // the curve's colour (VTK 9.1's vtkPlotPoints draws none). Empty: no bars; else as long as y.
    std::vector<double> y_error;
    bool points = true, line = false;
    int color = 0;           // palette_color(color); one run's data and fits share a colour
    bool right_axis = false; // plotted against the right-hand y axis (ChartOptions::y2_label)
    bool dotted = false;     // a thin dotted line, not data: a mark such as add_vem_stage_marks'
};

struct ChartOptions {
    std::string title, x_label, y_label, y2_label;
    bool log_x = false, log_y = false;  // non-positive values are dropped from a log axis
    bool legend = true;
    // Text size in pixels (axis labels 5/6 of it, the title 5/4, markers half): 0 = 2.8 % of the
    // view's height, at least 10 (images of any size look alike); a window sets its own, so that
    // every chart in it has one style whatever its pane's height.
    int font_size = 0;
    // Ticks on the x axis at these values with these labels, in place of VTK's own (e.g. where
    // each stage kind of a VEM history begins: vem_stage_ticks); empty = VTK's numbers.
    std::vector<std::pair<double, std::string>> x_ticks;
};

// Adds a vtkChartXY with one plot per curve (points and/or line), axis titles, legend, white
// background, to the view's scene. UserError when no curve has a point (after log filtering), or
// x and y (or a non-empty y_error) differ in length. Error bars widen the y range to hold them; on
// a log y axis a bar whose lower end is not positive reaches down to the axis. Legend entries need glDepthFunc(GL_LEQUAL) in the context (RENDERING.md).
void add_chart(vtkContextView* view, const std::vector<Curve>& curves, const ChartOptions& options);

// The axis range add_chart gives data spanning [lo, hi] (as drawn: log10 on log axes): 4 % of the
// span beyond each end, so points at the ends are not cut in half (VTK fits the data exactly);
// a single value v gets v -+ max(5 % of |v|, 0.5).
std::pair<double, double> padded_range(double lo, double hi);

// Where add_chart puts the legend: the corner whose box (40 % of the width, 30 % of the height)
// holds the fewest of the points, given in [0, 1]^2 of the plot area (u right, v up); ties go to
// the first in the order top right, top left, bottom right, bottom left.
enum class LegendCorner { top_right, top_left, bottom_right, bottom_left };
LegendCorner least_crowded_corner(const std::vector<std::pair<double, double>>& points_uv);

// The curves of one series of a result: its data as points (label: `label`, or the metric when
// empty) and each ResultFit on that series as a line sampled on 200 points over the data's x range
// (evaluate_fit) with "label: fit a = 1.23 +- 0.04, b = ... (R^2 = 0.998)" as its legend label.
// Fits whose model evaluate_fit does not know are drawn from ResultFit::curve when it has one
// value per row, else left out (data only). Which columns are drawn, and how, is the series' own
// PlotHints (ResultSeries::plot): its x column, each PlotLine's y column as points and/or a line on
// the left or right axis with its error column as bars. Without hints: the first column against
// each other column not ending in "_error" or "_sd", as points. A y column COLUMN whose line names
// no error column gets its bars from COLUMN_sd, else COLUMN_error, when the series has one (a
// study's series averaged over seeds carries the seeds' spread so).
// UserError when the result has no series of that name (the message lists those it has), or its
// hints name a column it does not have.
std::vector<Curve> curves_for_series(const Result& result, const std::string& series, const std::string& label = "",
                                     int color = 0);

// Title, axis labels and log axes for a series, from its PlotHints; without hints the title is
// "metric: series", the x label the x column's name and the y label the one left-axis y column's
// name (none when there are several: the legend names them).
ChartOptions chart_options_for_series(const Result& result, const std::string& series);

// The series that stands for the result where one chart per metric is drawn (the run report, the
// GUI's Compare view): the first whose hints say headline, else the first; "" when it has none.
std::string headline_series(const Result& result);

// The fitted model at each x for the SDK's models, by their one implementation: erfc
// (packlab/erfc_fit.hpp, erfc_exclusion_model_text, parameters a, b) and k-gamma
// (packlab/k_gamma.hpp, k_gamma_model_text, parameter k; 0 for x <= 0). Recognised by the model
// text or by ResultFit::name ("erfc", "k_gamma"). Empty for an unknown model or missing parameters.
std::vector<double> evaluate_fit(const ResultFit& fit, const std::vector<double>& x);

// Result{metric "vem", series "history"} from a VEM history.csv: columns cycle (row number, 0..),
// then every numeric column of the file (index, void_radius_rS, ..., cn, mean_overlap,
// max_overlap, ...) and stage_code (0 blowup, 1 cycle, 2 refine; another stage name the next
// code in the order first seen). Its x axis counts stages, of every kind: chart_options_for_series
// gives it vem_stage_ticks.
// UserError naming the file when it is missing, empty or malformed.
Result read_vem_history(const std::string& history_csv);

// Where each stage kind of a read_vem_history result begins, as x-axis ticks labelled with the
// kind and its own index ("blow-up 1", "cycle 1", "refine 1"), and plain indices between them,
// about 8 ticks in all. Empty when the result lacks the cycle, index or stage_code column.
std::vector<std::pair<double, std::string>> vem_stage_ticks(const Result& history);

// Several VEM histories in one chart (the GUI's Compare): their stage kinds begin at different x
// when their blow-up, cycle or refinement counts differ, so the first history's vem_stage_ticks
// would mislabel the others. When the histories' ticks differ, each history gets its own marks:
// a vertical line in its colour (`histories[k].second`, as its curves) where each of its kinds
// begins after its first stage, spanning the left-axis data already in `curves`, appended to
// `curves` (no legend entry); and options.x_ticks becomes one tick per kind beginning in any
// history, labelled with the kind ("cycle 1"; "cycle 1 / refine 1" where two differ at one x).
// When they agree (or there is one), options.x_ticks is the first's vem_stage_ticks, no lines.
void add_vem_stage_marks(const std::vector<std::pair<const Result*, int>>& histories, std::vector<Curve>& curves,
                         ChartOptions& options);

}  // namespace packlab::render
