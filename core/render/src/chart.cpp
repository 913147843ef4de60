// Charts: vtkChartXY from curves; curves from Result series; fit models; the VEM history.
#include "packlab/render/chart.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <fmt/format.h>
#include <map>
#include <optional>

#include "packlab/erfc_fit.hpp"
#include "packlab/k_gamma.hpp"

#include <vtkAxis.h>
#include <vtkChartLegend.h>
#include <vtkChartXY.h>
#include <vtkContextScene.h>
#include <vtkContextView.h>
#include <vtkDoubleArray.h>
#include <vtkNew.h>
#include <vtkPen.h>
#include <vtkPlot.h>
#include <vtkPlotLine.h>
#include <vtkPlotPoints.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkStringArray.h>
#include <vtkTable.h>
#include <vtkTextProperty.h>

#include "detail.hpp"
#include "packlab/render/csv_text.hpp"
#include "packlab/error.hpp"

namespace packlab::render {

namespace {

const ResultSeries& find_series(const Result& r, const std::string& name) {
    for (const auto& s : r.series)
        if (s.name == name) return s;
    std::vector<std::string> names;
    for (const auto& s : r.series) names.push_back(s.name);
    throw UserError(fmt::format("{}: no series '{}': the result has {}", r.metric, name,
                                names.empty() ? std::string("none") : fmt::format("{}", fmt::join(names, ", "))));
}

int column_of(const ResultSeries& s, const std::string& name) {
    for (std::size_t c = 0; c < s.columns.size(); ++c)
        if (s.columns[c] == name) return static_cast<int>(c);
    return -1;
}

bool ends_with(const std::string& s, const std::string& e) {
    return s.size() >= e.size() && s.compare(s.size() - e.size(), e.size(), e) == 0;
}

bool is_error_column(const std::string& column) { return ends_with(column, "_error") || ends_with(column, "_sd"); }

// The y columns as drawn: the hints' own, else every column after the first that is not an error.
std::vector<PlotLine> y_lines(const ResultSeries& s) {
    if (!s.plot.y.empty()) return s.plot.y;
    std::vector<PlotLine> ys;
    for (std::size_t c = 1; c < s.columns.size(); ++c)
        if (!is_error_column(s.columns[c])) {
            PlotLine l;
            l.column = s.columns[c];
            l.label = s.columns.size() > 2 ? s.columns[c] : "";
            ys.push_back(std::move(l));
        }
    return ys;
}

int required_column(const Result& r, const ResultSeries& s, const std::string& name, const char* role) {
    const int c = column_of(s, name);
    if (c < 0)
        throw UserError(fmt::format("{}/{}: the plot hints' {} column '{}' is not in the series (columns: {})", r.metric,
                                    s.name, role, name, fmt::join(s.columns, ", ")));
    return c;
}

std::vector<double> column_values(const ResultSeries& s, int c) {
    std::vector<double> v;
    v.reserve(s.rows.size());
    for (const auto& row : s.rows) v.push_back(c >= 0 && static_cast<std::size_t>(c) < row.size() ? row[c] : NAN);
    return v;
}

std::string fit_label(const std::string& label, const ResultFit& f) {
    std::string s = fmt::format("{}: {} fit", label, f.name);
    for (std::size_t p = 0; p < f.parameter_names.size() && p < f.parameters.size(); ++p) {
        const double e = p < f.errors.size() ? f.errors[p] : 0.0;
        s += fmt::format("{} {} = {:.4g}", p ? "," : "", f.parameter_names[p], f.parameters[p]);
        if (e > 0.0) s += fmt::format(" +- {:.2g}", e);
    }
    return s + fmt::format(" (R^2 = {:.4g})", f.r2);
}

double parameter(const ResultFit& f, const std::string& name, std::size_t position, bool& ok) {
    for (std::size_t p = 0; p < f.parameter_names.size() && p < f.parameters.size(); ++p)
        if (f.parameter_names[p] == name) return f.parameters[p];
    if (position < f.parameters.size()) return f.parameters[position];
    ok = false;
    return NAN;
}

std::pair<int, int> view_pixels(vtkContextView* view) {
    vtkRenderWindow* w = view->GetRenderWindow();
    if (!w) return {0, 0};
    const int* s = w->GetSize();
    return {s[0], s[1]};
}

}  // namespace

std::vector<double> evaluate_fit(const ResultFit& fit, const std::vector<double>& x) {
    // The SDK's models (packlab/erfc_fit.hpp, packlab/k_gamma.hpp), known by the model text they
    // write into ResultFit::model, so any plugin that fits them is drawn alike.
    const bool erfc = fit.model == erfc_exclusion_model_text || fit.name == "erfc";
    const bool kgamma = fit.model == k_gamma_model_text || fit.name == "k_gamma";
    std::vector<double> y;
    bool ok = true;
    if (erfc) {
        const double a = parameter(fit, "a", 0, ok), b = parameter(fit, "b", 1, ok);
        if (!ok) return {};
        for (double v : x) y.push_back(erfc_exclusion_model(v, a, b));
    } else if (kgamma) {
        const double k = parameter(fit, "k", 0, ok);
        if (!ok) return {};
        for (double v : x) y.push_back(k_gamma_density(v, k));
    }
    return y;
}

std::vector<Curve> curves_for_series(const Result& result, const std::string& series, const std::string& label,
                                     int color) {
    const ResultSeries& s = find_series(result, series);
    const std::string name = label.empty() ? result.metric : label;
    std::vector<Curve> out;
    const int x_col = s.plot.x.empty() ? 0 : required_column(result, s, s.plot.x, "x");
    const std::vector<double> x = column_values(s, x_col);
    for (const PlotLine& y : y_lines(s)) {
        Curve c;
        c.label = y.label.empty() ? name : fmt::format("{} {}", name, y.label);
        c.x = x;
        c.y = column_values(s, required_column(result, s, y.column, "y"));
        int error = y.error.empty() ? column_of(s, y.column + "_sd") : required_column(result, s, y.error, "error");
        if (y.error.empty() && error < 0) error = column_of(s, y.column + "_error");
        if (error >= 0 && y.points) c.y_error = column_values(s, error);
        c.points = y.points;
        c.line = y.line;
        c.color = color;
        c.right_axis = y.right_axis;
        out.push_back(std::move(c));
    }
    double lo = INFINITY, hi = -INFINITY;
    for (double v : x)
        if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    for (const auto& f : result.fits) {
        if (f.series != series) continue;
        Curve c;
        c.label = fit_label(name, f);
        c.points = false;
        c.line = true;
        c.color = color;
        if (lo < hi) {
            const int n = 200;
            for (int i = 0; i < n; ++i) c.x.push_back(lo + (hi - lo) * i / (n - 1));
            c.y = evaluate_fit(f, c.x);
        }
        if (c.y.empty()) {  // unknown model: the stored curve, else data only
            if (f.curve.size() != x.size() || x.empty()) continue;
            c.x = x;
            c.y = f.curve;
        }
        out.push_back(std::move(c));
    }
    return out;
}

ChartOptions chart_options_for_series(const Result& result, const std::string& series) {
    const ResultSeries& s = find_series(result, series);
    const PlotHints& h = s.plot;
    ChartOptions o;
    o.title = h.title.empty() ? fmt::format("{}: {}", result.metric, series) : h.title;
    o.x_label = !h.x_label.empty() ? h.x_label : !h.x.empty() ? h.x : s.columns.empty() ? "" : s.columns[0];
    o.log_x = h.log_x;
    o.log_y = h.log_y;
    if (result.metric == "vem" && series == "history") o.x_ticks = vem_stage_ticks(result);
    o.y2_label = h.y2_label;
    if (!h.y_label.empty()) {
        o.y_label = h.y_label;
    } else {  // the one left-axis column's name; several: no title (the legend names them)
        std::vector<std::string> left;
        for (const PlotLine& l : y_lines(s))
            if (!l.right_axis) left.push_back(l.column);
        if (left.size() == 1) o.y_label = left.front();
    }
    return o;
}

std::string headline_series(const Result& result) {
    for (const auto& s : result.series)
        if (s.plot.headline) return s.name;
    return result.series.empty() ? std::string() : result.series.front().name;
}

void add_chart(vtkContextView* view, const std::vector<Curve>& curves, const ChartOptions& o) {
    if (!view) throw UserError("chart: no view");
    const auto [pw, ph] = view_pixels(view);
    (void)pw;
    const int font = o.font_size > 0 ? o.font_size
                     : ph > 0        ? std::max(10, static_cast<int>(std::lround(0.028 * ph)))
                                     : 14;
    vtkNew<vtkChartXY> chart;
    const Rgb bg = background_color(), fg = foreground_color();
    view->GetRenderer()->SetBackground(bg[0], bg[1], bg[2]);
    std::size_t drawn = 0;
    bool right = false;
    // The data's extent per axis (as drawn: log10 on log axes), for ranges with a margin.
    struct Extent {
        double lo = std::numeric_limits<double>::infinity(), hi = -std::numeric_limits<double>::infinity();
        void add(double v) { lo = std::min(lo, v), hi = std::max(hi, v); }
    } x_extent, y_extent, y2_extent;
    struct DrawnPoint {
        double x, y;
        bool right;
    };
    std::vector<DrawnPoint> drawn_points;  // for placing the legend where the data is not
    // Error bars, as drawn; drawn after the loop, when the x span (for the caps) and the y axis
    // (for bars that reach below zero on a log axis) are known.
    struct Bar {
        double x, lo, hi;  // lo NaN: down to the axis (log axis, y - error <= 0)
    };
    struct Bars {
        std::vector<Bar> bars;
        int color;
        bool right;
    };
    std::vector<Bars> all_bars;
    for (std::size_t k = 0; k < curves.size(); ++k) {
        const Curve& c = curves[k];
        if (c.x.size() != c.y.size())
            throw UserError(fmt::format("chart: curve '{}' has {} x values and {} y values", c.label, c.x.size(),
                                        c.y.size()));
        if (!c.y_error.empty() && c.y_error.size() != c.y.size())
            throw UserError(fmt::format("chart: curve '{}' has {} y values and {} y errors", c.label, c.y.size(),
                                        c.y_error.size()));
        Bars bars{{}, c.color, c.right_axis};
        const bool log_this_y = o.log_y && !c.right_axis;
        vtkNew<vtkDoubleArray> xa, ya;
        xa->SetName("x");
        ya->SetName(c.label.empty() ? fmt::format("curve {}", k).c_str() : c.label.c_str());
        for (std::size_t i = 0; i < c.x.size(); ++i) {
            const double xv = c.x[i], yv = c.y[i];
            if (!std::isfinite(xv) || !std::isfinite(yv)) continue;
            if ((o.log_x && xv <= 0.0) || (o.log_y && !c.right_axis && yv <= 0.0)) continue;
            // Log axes are drawn as log10 of the data on linear axes: Debian's VTK 9.1 charts draw
            // nothing with vtkAxis::SetLogScale here (seen in the run report's sigma/E plot).
            xa->InsertNextValue(o.log_x ? std::log10(xv) : xv);
            ya->InsertNextValue(o.log_y && !c.right_axis ? std::log10(yv) : yv);
            x_extent.add(xa->GetValue(xa->GetNumberOfTuples() - 1));
            (c.right_axis ? y2_extent : y_extent).add(ya->GetValue(ya->GetNumberOfTuples() - 1));
            drawn_points.push_back({xa->GetValue(xa->GetNumberOfTuples() - 1), ya->GetValue(ya->GetNumberOfTuples() - 1),
                                    c.right_axis});
            const double e = c.y_error.empty() ? 0.0 : c.y_error[i];
            if (std::isfinite(e) && e > 0.0) {
                Bar b{xa->GetValue(xa->GetNumberOfTuples() - 1), NAN, log_this_y ? std::log10(yv + e) : yv + e};
                if (!log_this_y) b.lo = yv - e;
                else if (yv - e > 0.0) b.lo = std::log10(yv - e);
                auto& extent = c.right_axis ? y2_extent : y_extent;
                extent.add(b.hi);
                if (std::isfinite(b.lo)) extent.add(b.lo);
                bars.bars.push_back(b);
            }
        }
        if (!bars.bars.empty()) all_bars.push_back(std::move(bars));
        if (xa->GetNumberOfTuples() == 0) continue;
        vtkNew<vtkTable> table;
        table->AddColumn(xa);
        table->AddColumn(ya);
        // A line needs two points (VTK warns "Attempted to paint a line with <2 points" for one, e.g.
        // at a run's first stage): a single point is drawn as a marker, so it is still seen.
        const bool as_line = c.line && xa->GetNumberOfTuples() >= 2;
        vtkPlot* plot = chart->AddPlot(as_line ? vtkChart::LINE : vtkChart::POINTS);
        plot->SetInputData(table, 0, 1);
        const Rgb col = palette_color(c.color);
        plot->SetColor(col[0], col[1], col[2]);
        plot->SetWidth(c.line ? 2.0f : 1.0f);
        if (auto* pp = vtkPlotPoints::SafeDownCast(plot)) {
            pp->SetMarkerStyle(c.points || !as_line ? vtkPlotPoints::CIRCLE : vtkPlotPoints::NONE);
            pp->SetMarkerSize(std::max(5.0f, static_cast<float>(font) * 0.5f));
        }
        if (as_line && c.points) plot->GetPen()->SetLineType(vtkPen::SOLID_LINE);
        if (as_line && c.right_axis && !c.points) plot->GetPen()->SetLineType(vtkPen::DASH_LINE);
        if (as_line && c.dotted) {
            plot->SetWidth(1.0f);
            plot->GetPen()->SetLineType(vtkPen::DOT_LINE);
        }
        plot->SetLabel(c.label);
        plot->SetLegendVisibility(!c.label.empty());
        if (c.right_axis) {
            chart->SetPlotCorner(plot, 1);
            right = true;
        }
        ++drawn;
    }
    if (drawn == 0) throw UserError(fmt::format("chart '{}': no curve has a point to draw", o.title));
    // Each curve's bars as one line plot of separate segments (PolyLine off: point pairs): the
    // bar, and a cap at each end 1.6 % of the x axis wide.
    for (const Bars& bars : all_bars) {
        const auto [x_lo, x_hi] = padded_range(x_extent.lo, x_extent.hi);
        const double cap = 0.008 * (x_hi - x_lo);
        const Extent& ye = bars.right ? y2_extent : y_extent;
        const double floor = padded_range(ye.lo, ye.hi).first;
        vtkNew<vtkDoubleArray> xa, ya;
        xa->SetName("x");
        ya->SetName("error");
        const auto segment = [&](double x0, double y0, double x1, double y1) {
            xa->InsertNextValue(x0), ya->InsertNextValue(y0);
            xa->InsertNextValue(x1), ya->InsertNextValue(y1);
        };
        for (const Bar& b : bars.bars) {
            segment(b.x, std::isfinite(b.lo) ? b.lo : floor, b.x, b.hi);
            segment(b.x - cap, b.hi, b.x + cap, b.hi);
            if (std::isfinite(b.lo)) segment(b.x - cap, b.lo, b.x + cap, b.lo);
        }
        vtkNew<vtkTable> table;
        table->AddColumn(xa);
        table->AddColumn(ya);
        vtkNew<vtkPlotLine> plot;
        plot->SetPolyLine(false);
        plot->SetInputData(table, 0, 1);
        const Rgb col = palette_color(bars.color);
        plot->SetColor(col[0], col[1], col[2]);
        plot->SetWidth(1.5f);
        plot->SetMarkerStyle(vtkPlotPoints::NONE);
        plot->SetLegendVisibility(false);
        chart->AddPlot(plot);
        if (bars.right) chart->SetPlotCorner(plot, 1);
    }

    chart->SetTitle(o.title);
    detail::style_text(chart->GetTitleProperties(), font + font / 4, true);
    const auto style_axis = [&](int which, const std::string& title, bool log) {
        vtkAxis* a = chart->GetAxis(which);
        a->SetTitle(log ? "log10(" + title + ")" : title);
        detail::style_text(a->GetTitleProperties(), font);
        detail::style_text(a->GetLabelProperties(), font * 5 / 6);
        a->GetPen()->SetColorF(fg[0], fg[1], fg[2]);
    };
    const auto fit_axis = [&](int which, const Extent& e) {
        if (!(e.lo <= e.hi)) return;
        const auto [lo, hi] = padded_range(e.lo, e.hi);
        vtkAxis* a = chart->GetAxis(which);
        a->SetBehavior(vtkAxis::FIXED);
        a->SetRange(lo, hi);
    };
    fit_axis(vtkAxis::BOTTOM, x_extent);
    fit_axis(vtkAxis::LEFT, y_extent);
    if (right) fit_axis(vtkAxis::RIGHT, y2_extent);
    style_axis(vtkAxis::BOTTOM, o.x_label, o.log_x);
    style_axis(vtkAxis::LEFT, o.y_label, o.log_y);
    if (right) style_axis(vtkAxis::RIGHT, o.y2_label, false);
    if (!o.x_ticks.empty()) {
        vtkNew<vtkDoubleArray> positions;
        vtkNew<vtkStringArray> labels;
        for (const auto& [x, label] : o.x_ticks) {
            if (o.log_x && x <= 0.0) continue;
            positions->InsertNextValue(o.log_x ? std::log10(x) : x);
            labels->InsertNextValue(label);
        }
        chart->GetAxis(vtkAxis::BOTTOM)->SetCustomTickPositions(positions, labels);
    }
    chart->SetShowLegend(o.legend);
    if (o.legend) {
        vtkChartLegend* legend = chart->GetLegend();
        // A legend over the data hides it (VEM histories rise at the end): the emptiest corner.
        const auto norm = [](double v, const Extent& e) {
            const auto [lo, hi] = padded_range(e.lo, e.hi);
            return (v - lo) / (hi - lo);
        };
        std::vector<std::pair<double, double>> uv;
        uv.reserve(drawn_points.size());
        for (const DrawnPoint& pt : drawn_points)
            uv.emplace_back(norm(pt.x, x_extent), norm(pt.y, pt.right ? y2_extent : y_extent));
        const LegendCorner corner = least_crowded_corner(uv);
        const bool at_right = corner == LegendCorner::top_right || corner == LegendCorner::bottom_right;
        const bool at_top = corner == LegendCorner::top_right || corner == LegendCorner::top_left;
        legend->SetHorizontalAlignment(at_right ? vtkChartLegend::RIGHT : vtkChartLegend::LEFT);
        legend->SetVerticalAlignment(at_top ? vtkChartLegend::TOP : vtkChartLegend::BOTTOM);
        legend->SetLabelSize(font * 5 / 6);
    }
    view->GetScene()->AddItem(chart);
}

std::pair<double, double> padded_range(double lo, double hi) {
    const double span = hi - lo;
    const double pad = span > 0.0 ? 0.04 * span : std::max(0.05 * std::abs(lo), 0.5);
    return {lo - pad, hi + pad};
}

LegendCorner least_crowded_corner(const std::vector<std::pair<double, double>>& points_uv) {
    const LegendCorner order[] = {LegendCorner::top_right, LegendCorner::top_left, LegendCorner::bottom_right,
                                  LegendCorner::bottom_left};
    LegendCorner best = order[0];
    std::size_t best_count = std::numeric_limits<std::size_t>::max();
    for (const LegendCorner c : order) {
        const bool at_right = c == LegendCorner::top_right || c == LegendCorner::bottom_right;
        const bool at_top = c == LegendCorner::top_right || c == LegendCorner::top_left;
        std::size_t count = 0;
        for (const auto& [u, v] : points_uv) count += (at_right ? u > 0.6 : u < 0.4) && (at_top ? v > 0.7 : v < 0.3);
        if (count < best_count) best = c, best_count = count;
    }
    return best;
}

namespace {

std::string stage_kind_name(int code) {
    static const char* const kinds[] = {"blow-up", "cycle", "refine"};
    return code >= 0 && code < 3 ? std::string(kinds[code]) : fmt::format("stage {}", code);
}

// The stage columns of a read_vem_history result (its first series), if it has them.
struct StageRows {
    const ResultSeries& s;
    std::size_t x, index, code;
    std::size_t size() const { return s.rows.size(); }
    double x_at(std::size_t i) const { return s.rows[i][x]; }
    long long index_at(std::size_t i) const { return static_cast<long long>(s.rows[i][index]); }
    int code_at(std::size_t i) const { return static_cast<int>(s.rows[i][code]); }
    bool kind_begins(std::size_t i) const { return i == 0 || code_at(i) != code_at(i - 1); }
    std::string kind_label(std::size_t i) const { return fmt::format("{} {}", stage_kind_name(code_at(i)), index_at(i)); }
};

std::optional<StageRows> stage_rows(const Result& history) {
    if (history.series.empty()) return std::nullopt;
    const ResultSeries& s = history.series.front();
    const int x = column_of(s, "cycle"), index = column_of(s, "index"), code = column_of(s, "stage_code");
    if (x < 0 || index < 0 || code < 0) return std::nullopt;
    return StageRows{s, static_cast<std::size_t>(x), static_cast<std::size_t>(index), static_cast<std::size_t>(code)};
}

// Where each stage kind of a read_vem_history result begins: (x, "cycle 1"), in row order.
std::vector<std::pair<double, std::string>> stage_kind_starts(const Result& history) {
    std::vector<std::pair<double, std::string>> starts;
    const auto rows = stage_rows(history);
    if (!rows) return starts;
    for (std::size_t i = 0; i < rows->size(); ++i)
        if (rows->kind_begins(i)) starts.emplace_back(rows->x_at(i), rows->kind_label(i));
    return starts;
}

}  // namespace

void add_vem_stage_marks(const std::vector<std::pair<const Result*, int>>& histories, std::vector<Curve>& curves,
                         ChartOptions& options) {
    if (histories.empty()) return;
    options.x_ticks = vem_stage_ticks(*histories.front().first);
    std::vector<std::vector<std::pair<double, std::string>>> starts;
    for (const auto& h : histories) starts.push_back(stage_kind_starts(*h.first));
    if (std::all_of(starts.begin(), starts.end(), [&](const auto& s) { return s == starts.front(); })) return;
    // The left-axis data's y extent: each line spans the plot as drawn.
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const Curve& c : curves)
        if (!c.right_axis)
            for (double y : c.y)
                if (std::isfinite(y)) lo = std::min(lo, y), hi = std::max(hi, y);
    std::map<double, std::vector<std::string>> named;  // x -> the kinds beginning there, in any history
    for (std::size_t k = 0; k < histories.size(); ++k)
        for (std::size_t i = 0; i < starts[k].size(); ++i) {
            const auto& [x, label] = starts[k][i];
            auto& at = named[x];
            if (std::find(at.begin(), at.end(), label) == at.end()) at.push_back(label);
            if (i == 0 || !(lo <= hi)) continue;  // the first stage is the axis' start for all
            Curve line;
            line.x = {x, x};
            line.y = {lo, hi};
            line.points = false;
            line.line = true;
            line.dotted = true;
            line.color = histories[k].second;
            curves.push_back(std::move(line));
        }
    options.x_ticks.clear();
    for (const auto& [x, labels] : named) {
        std::string text;
        for (const auto& l : labels) text += (text.empty() ? "" : " / ") + l;
        options.x_ticks.emplace_back(x, text);
    }
}

std::vector<std::pair<double, std::string>> vem_stage_ticks(const Result& history) {
    std::vector<std::pair<double, std::string>> ticks;
    const auto rows = stage_rows(history);
    if (!rows) return ticks;
    // About 8 ticks in all: the first stage of each kind, named, and every `every`-th stage of a
    // kind between, numbered, unless the next kind begins within half of `every` (labels collide).
    const std::size_t n = rows->size();
    const std::size_t every = std::max<std::size_t>(1, (n + 7) / 8);
    std::size_t kind_start = 0, next_kind = 0;
    for (std::size_t i = 0; i < n; ++i) {
        if (rows->kind_begins(i)) {
            kind_start = i;
            for (next_kind = i + 1; next_kind < n && rows->code_at(next_kind) == rows->code_at(i);) ++next_kind;
            ticks.emplace_back(rows->x_at(i), rows->kind_label(i));
        } else if ((i - kind_start) % every == 0 && 2 * (next_kind - i) > every) {
            ticks.emplace_back(rows->x_at(i), fmt::format("{}", rows->index_at(i)));
        }
    }
    return ticks;
}

Result read_vem_history(const std::string& path) {
    const CsvText text = read_csv_text(path, "cannot read the VEM history (missing or unreadable)",
                                                       "the VEM history is empty (no header line)");
    const std::vector<std::string>& header = text.header;
    const int stage_col = [&] {
        for (std::size_t c = 0; c < header.size(); ++c)
            if (header[c] == "stage") return static_cast<int>(c);
        return -1;
    }();
    bool has_cn = false;
    for (const auto& h : header) has_cn = has_cn || h == "cn";
    if (!has_cn)
        throw UserError(fmt::format("{}: not a VEM history: no 'cn' column in the header '{}'", path,
                                    fmt::join(header, ",")));
    Result r;
    r.metric = "vem";
    ResultSeries s;
    s.name = "history";
    s.doc = "VEM history: one row per stage (history.csv): blow-up steps, cycles, refinement trials";
    s.columns.push_back("cycle");
    for (std::size_t c = 0; c < header.size(); ++c)
        if (static_cast<int>(c) != stage_col) s.columns.push_back(header[c]);
    if (stage_col >= 0) s.columns.push_back("stage_code");
    // Fixed codes for the VEM's stage kinds, so that vem_stage_ticks can name them; any other
    // name gets the next code in the order first seen.
    std::map<std::string, int> stages = {{"blowup", 0}, {"cycle", 1}, {"refine", 2}};
    for (const auto& text_row : text.rows) {
        const auto& f = text_row.fields;
        std::vector<double> row{static_cast<double>(s.rows.size())};
        for (std::size_t c = 0; c < f.size(); ++c)
            if (static_cast<int>(c) != stage_col) row.push_back(detail::csv_number(path, text_row.line, f[c], header[c]));
        if (stage_col >= 0) {
            auto it = stages.emplace(f[stage_col], static_cast<int>(stages.size())).first;
            row.push_back(it->second);
        }
        s.rows.push_back(std::move(row));
    }
    if (s.rows.empty()) throw UserError(fmt::format("{}: the VEM history has no rows", path));
    // CN with markers on the left axis; the maximum overlap (when the file has it) dashed on the right.
    s.plot.x = "cycle";
    s.plot.title = "VEM history";
    s.plot.x_label = "stage (blow-ups, cycles, refinements)";
    s.plot.y_label = "CN";
    s.plot.headline = true;
    s.plot.y.push_back({"cn", "CN", true, true, false, ""});
    if (std::find(s.columns.begin(), s.columns.end(), "max_overlap") != s.columns.end()) {
        s.plot.y.push_back({"max_overlap", "max overlap", false, true, true, ""});
        s.plot.y2_label = "max overlap / d_S";
    }
    r.series.push_back(std::move(s));
    return r;
}

}  // namespace packlab::render
