// A study's [[figure]]s as curves: scalars over the points with their fits, or a metric's series
// averaged over the seeds of each point.
#include "packlab/render/study_charts.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "packlab/error.hpp"
#include "packlab/render/results_reader.hpp"

namespace fs = std::filesystem;

namespace packlab::render {

namespace {

using json = nlohmann::ordered_json;

constexpr int fit_samples = 200;

std::string last_part(const std::string& key) { return key.substr(key.rfind('.') + 1); }

bool passes(const SweepPoint& p, const std::vector<std::pair<std::string, std::string>>& where) {
    return std::all_of(where.begin(), where.end(),
                       [&](const auto& w) { return std::find(p.values.begin(), p.values.end(), w) != p.values.end(); });
}

// "NAME: p = v +- e, ... (R^2 = r)" from a fit entry of study.json: every number with a NAME_error
// beside it is a parameter (the study's fits all write them so).
std::string fit_entry_label(const std::string& name, const json& entry) {
    std::string params;
    for (const auto& [key, value] : entry.items()) {
        if (!value.is_number() || !entry.contains(key + "_error")) continue;
        params += fmt::format("{}{} = {:.4g}", params.empty() ? "" : ", ", key, value.get<double>());
        const json& e = entry[key + "_error"];
        if (e.is_number() && e.get<double>() > 0) params += fmt::format(" +- {:.2g}", e.get<double>());
    }
    std::string label = fmt::format("{}: {}", name, params);
    if (entry.contains("r2") && entry["r2"].is_number()) label += fmt::format(" (R^2 = {:.4g})", entry["r2"].get<double>());
    return label;
}

double number(const json& entry, const char* key, const std::string& fit) {
    if (!entry.contains(key) || !entry[key].is_number())
        throw UserError(fmt::format("fit {}: its entry has no number '{}'", fit, key));
    return entry[key].get<double>();
}

std::vector<double> samples(double lo, double hi) {
    std::vector<double> x;
    for (int i = 0; i < fit_samples; ++i) x.push_back(lo + (hi - lo) * i / (fit_samples - 1));
    return x;
}

// The fit entry for a group: the one whose `by` value (named by the key's last part) is `group`;
// without `by`, the only one.
const json* entry_for(const json& list, const std::string& by, double group) {
    if (!list.is_array()) return nullptr;
    for (const auto& e : list) {
        if (by.empty()) return &e;
        const std::string k = last_part(by);
        if (e.contains(k) && e[k].is_number() && std::abs(e[k].get<double>() - group) <= 1e-12 * std::max(1.0, std::abs(group)))
            return &e;
    }
    return nullptr;
}

std::string group_label(const StudyFigureSpec& f, double group) {
    return f.by.empty() ? (f.inverse_y ? "1/" + f.y : f.y) : fmt::format("{} = {}", last_part(f.by), group);
}

StudyChart scalar_chart(const Study& study, const std::vector<PointSummary>& all, const json& fits,
                        const StudyFigureSpec& f) {
    StudyChart chart;
    std::vector<PointSummary> points;  // those with runs that pass `where` and have x and y
    for (const auto& s : all) {
        if (s.runs.empty() || !passes(study.points[s.point], f.where)) continue;
        // One point at a time, so that a point without the scalars is left out, not the figure.
        try {
            study_curves(study, {s}, f.x, f.y, f.by, f.inverse_y);
            points.push_back(s);
        } catch (const std::exception& e) {
            chart.notes.push_back(fmt::format("left out: {}", e.what()));
        }
    }
    const auto groups = study_curves(study, points, f.x, f.y, f.by, f.inverse_y);
    const json* fit = nullptr;
    if (!f.fit.empty()) {
        if (fits.contains(f.fit)) fit = &fits[f.fit];
        else chart.notes.push_back(fmt::format("fit {}: not in the study's fits", f.fit));
    }
    if (fit && fit->is_object() && fit->contains("error")) {  // the whole fit failed
        chart.notes.push_back(fmt::format("fit {}: not drawn: {}", f.fit, (*fit)["error"].get<std::string>()));
        fit = nullptr;
    }
    const bool extremes = fit && fit->is_object();
    double x_lo = INFINITY, x_hi = -INFINITY;
    int color = 0;
    for (const auto& [group, unsorted] : groups) {
        std::vector<StudyPoint> curve = unsorted;
        std::stable_sort(curve.begin(), curve.end(), [](const auto& a, const auto& b) { return a.x < b.x; });
        double scale = 1;
        if (f.normalise == "max") {
            scale = -INFINITY;
            for (const auto& p : curve) scale = std::max(scale, p.mean);
            if (!(scale > 0) || !std::isfinite(scale)) {
                chart.notes.push_back(fmt::format("{}: not normalised: its largest y is {}", group_label(f, group), scale));
                scale = 1;
            }
        }
        Curve data;
        data.label = group_label(f, group);
        data.color = color;
        for (const auto& p : curve) {
            data.x.push_back(p.x);
            data.y.push_back(p.mean / scale);
            data.y_error.push_back(p.sd / scale);
            x_lo = std::min(x_lo, p.x), x_hi = std::max(x_hi, p.x);
        }
        chart.curves.push_back(data);
        if (fit && !extremes) {
            const json* entry = entry_for(*fit, f.by, group);
            if (!entry) {
                chart.notes.push_back(fmt::format("fit {}: no entry for {}", f.fit, group_label(f, group)));
            } else if (entry->contains("error")) {
                chart.notes.push_back(fmt::format("fit {} at {}: not drawn: {}", f.fit, group_label(f, group),
                                                  (*entry)["error"].get<std::string>()));
            } else if (data.x.front() < data.x.back()) {
                Curve line;
                line.label = fit_entry_label(f.fit, *entry) + (f.normalise == "max" ? ", drawn / the curve's max" : "");
                line.points = false;
                line.line = true;
                line.color = color;
                line.x = samples(data.x.front(), data.x.back());
                const bool law = entry->contains("inv_k0");  // inverse_k_law, else a line
                for (double x : line.x)
                    line.y.push_back((law ? number(*entry, "inv_k0", f.fit) +
                                                number(*entry, "a", f.fit) * std::exp(number(*entry, "beta", f.fit) * x)
                                          : number(*entry, "slope", f.fit) * x + number(*entry, "intercept", f.fit)) /
                                     scale);
                chart.curves.push_back(std::move(line));
            }
        }
        ++color;
    }
    if (chart.curves.empty())
        throw UserError(fmt::format("figure {}: no point has both '{}' and '{}'{}", f.name, f.x, f.y,
                                    chart.notes.empty() ? "" : fmt::format(" ({})", chart.notes.front())));
    if (extremes) {
        // a_max and a_min against the fit's `by` (this figure's x), drawn to where they cross.
        const json& inter = (*fit)["intersection"];
        const double x0 = number(inter, "volume_fraction", f.fit), y0 = number(inter, "a", f.fit);
        const double lo = std::min(x_lo, x0), hi = std::max(x_hi, x0);
        for (const char* which : {"a_max", "a_min"}) {
            const json& l = (*fit)[which];
            Curve line;
            line.label = fit_entry_label(fmt::format("{} {}", f.fit, which), l);
            line.points = false;
            line.line = true;
            line.color = color++;
            line.x = samples(lo, hi);
            for (double x : line.x) line.y.push_back(number(l, "slope", f.fit) * x + number(l, "intercept", f.fit));
            chart.curves.push_back(std::move(line));
        }
        Curve cross;
        cross.label = fmt::format("{} intersection ({:.4g}, {:.4g})", f.fit, x0, y0);
        cross.x = {x0};
        cross.y = {y0};
        cross.color = color;
        chart.curves.push_back(std::move(cross));
    }
    chart.options.title = !f.title.empty() ? f.title
                                           : fmt::format("{}{} against {}{}", f.inverse_y ? "1/" : "", f.y, f.x,
                                                         f.by.empty() ? "" : ", by " + last_part(f.by));
    chart.options.x_label = f.x;
    chart.options.y_label = fmt::format("{}{}{}", f.inverse_y ? "1/" : "", f.y, f.normalise == "max" ? " / max" : "");
    chart.options.log_x = f.log_x;
    chart.options.log_y = f.log_y;
    return chart;
}

// The point's values that tell it apart in the figure: those the folder label names (the keys
// that vary) and `where` does not fix.
std::string point_legend(const SweepPoint& p, const StudyFigureSpec& f) {
    std::string out;
    for (const auto& [key, value] : p.values) {
        const std::string part = last_part(key) + "=" + value;
        if (std::find(f.where.begin(), f.where.end(), std::make_pair(key, value)) != f.where.end()) continue;
        if (p.label.find(part) == std::string::npos) continue;
        out += (out.empty() ? "" : ", ") + last_part(key) + " = " + value;
    }
    return out.empty() ? p.label : out;
}

bool same_grid(const std::vector<double>& a, const std::vector<double>& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i)
        if (!(std::abs(a[i] - b[i]) <= 1e-9 * std::max({1.0, std::abs(a[i]), std::abs(b[i])}))) return false;
    return true;
}

const ResultSeries* series_of(const Result& r, const std::string& name) {
    for (const auto& s : r.series)
        if (s.name == name) return &s;
    return nullptr;
}

StudyChart series_chart(const Study& study, const std::vector<PointSummary>& all, const StudyFigureSpec& f,
                        const std::string& dir) {
    StudyChart chart;
    const std::string metric = f.series.substr(0, f.series.find('/'));
    const std::string series = f.series.substr(f.series.find('/') + 1);
    std::vector<Result> kept;  // every run's result drawn, for the chart's axes
    int color = 0;
    for (const auto& s : all) {
        const SweepPoint& p = study.points[s.point];
        if (s.runs.empty() || !passes(p, f.where)) continue;
        std::vector<Result> runs;
        std::vector<std::string> names;
        for (const auto& run : s.runs) {
            try {
                bool found = false;
                for (auto& r : read_results((fs::path(dir) / run / "results.json").string()))
                    if (r.metric == metric && !found) {
                        if (!series_of(r, series)) throw UserError(fmt::format("{} has no series '{}'", metric, series));
                        runs.push_back(std::move(r));
                        names.push_back(fs::path(run).filename().string());
                        found = true;
                    }
                if (!found) chart.notes.push_back(fmt::format("left out: {}: no {} results", run, metric));
            } catch (const std::exception& e) {
                chart.notes.push_back(fmt::format("left out: {}: {}", run, e.what()));
            }
        }
        if (runs.empty()) continue;
        const std::string legend = point_legend(p, f);
        bool grid = true;
        const std::vector<double> x0 = curves_for_series(runs.front(), series).front().x;
        for (const auto& r : runs) grid = grid && same_grid(x0, curves_for_series(r, series).front().x);
        if (grid) {
            const Result mean = mean_series_result(runs, series);
            for (auto& c : curves_for_series(mean, series, fmt::format("{} (n = {})", legend, runs.size()), color))
                chart.curves.push_back(std::move(c));
        } else {
            chart.notes.push_back(fmt::format("{}: the seeds' series have different x grids: each run is drawn on its "
                                              "own instead of their mean", p.label));
            // One legend entry per point (the first run's, its fits with its own parameters); the
            // other runs in the same colour, unlabelled, so the legend stays readable.
            for (std::size_t k = 0; k < runs.size(); ++k)
                for (auto& c : curves_for_series(runs[k], series, fmt::format("{}, seed {}", legend, names[k].substr(names[k].rfind("-s") + 2)), color)) {
                    if (k > 0) c.label.clear();
                    chart.curves.push_back(std::move(c));
                }
        }
        kept.push_back(runs.front());
        ++color;
    }
    if (kept.empty())
        throw UserError(fmt::format("figure {}: no finished run has the series {}{}", f.name, f.series,
                                    chart.notes.empty() ? "" : fmt::format(" ({})", chart.notes.front())));
    chart.options = chart_options_for_series(kept.front(), series);
    if (!f.title.empty()) chart.options.title = f.title;
    return chart;
}

}  // namespace

Result mean_series_result(const std::vector<Result>& runs, const std::string& series) {
    if (runs.empty()) throw UserError(fmt::format("series {}: no runs to average", series));
    const ResultSeries* s0 = series_of(runs.front(), series);
    if (!s0) throw UserError(fmt::format("{}: no series '{}'", runs.front().metric, series));
    const std::size_t n = runs.size();
    for (const auto& r : runs) {
        const ResultSeries* s = series_of(r, series);
        if (!s || s->columns != s0->columns || s->rows.size() != s0->rows.size())
            throw UserError(fmt::format("{}: series '{}' differs in its columns or rows between the runs", r.metric, series));
    }
    Result out;
    out.metric = runs.front().metric;
    ResultSeries m;
    m.name = s0->name;
    m.doc = fmt::format("{} averaged over {} run{}", s0->doc, n, n == 1 ? "" : "s");
    m.columns = s0->columns;
    std::vector<std::size_t> spread;  // columns that get a _sd column
    for (std::size_t c = 0; c < s0->columns.size(); ++c) {
        const std::string& name = s0->columns[c];
        const bool is_error = name.size() >= 6 && name.compare(name.size() - 6, 6, "_error") == 0;
        const bool has_sd = std::find(m.columns.begin(), m.columns.end(), name + "_sd") != m.columns.end();
        if (!is_error && !has_sd) spread.push_back(c);
    }
    for (std::size_t c : spread) m.columns.push_back(s0->columns[c] + "_sd");
    // Drawn as the runs are, but with the seeds' spread as the error bars.
    m.plot = s0->plot;
    for (PlotLine& l : m.plot.y)
        for (std::size_t c : spread)
            if (s0->columns[c] == l.column) l.error = l.column + "_sd";
    for (std::size_t row = 0; row < s0->rows.size(); ++row) {
        std::vector<double> mean(s0->columns.size()), sd;
        for (std::size_t c = 0; c < s0->columns.size(); ++c) {
            std::vector<double> v;
            for (const auto& r : runs) {
                const auto& cells = series_of(r, series)->rows[row];
                v.push_back(c < cells.size() ? cells[c] : NAN);
            }
            double sum = 0;
            for (double x : v) sum += x;
            mean[c] = sum / double(n);
            double ss = 0;
            for (double x : v) ss += (x - mean[c]) * (x - mean[c]);
            if (std::find(spread.begin(), spread.end(), c) != spread.end())
                sd.push_back(n > 1 ? std::sqrt(ss / double(n - 1)) : 0.0);
        }
        mean.insert(mean.end(), sd.begin(), sd.end());
        m.rows.push_back(std::move(mean));
    }
    out.series.push_back(std::move(m));
    // Fits of the series present in every run with the same parameters: the parameters' mean.
    for (const auto& f0 : runs.front().fits) {
        if (f0.series != series) continue;
        std::vector<const ResultFit*> same;
        for (const auto& r : runs)
            for (const auto& f : r.fits)
                if (f.series == series && f.name == f0.name && f.parameter_names == f0.parameter_names &&
                    f.parameters.size() == f0.parameters.size()) {
                    same.push_back(&f);
                    break;
                }
        if (same.size() != n) continue;
        ResultFit mf = f0;
        mf.r2 = 0;
        for (std::size_t p = 0; p < f0.parameters.size(); ++p) {
            double sum = 0, ss = 0;
            for (const auto* f : same) sum += f->parameters[p];
            const double mean = sum / double(n);
            for (const auto* f : same) ss += (f->parameters[p] - mean) * (f->parameters[p] - mean);
            mf.parameters[p] = mean;
            if (n > 1) {
                if (mf.errors.size() < mf.parameters.size()) mf.errors.resize(mf.parameters.size(), 0.0);
                mf.errors[p] = std::sqrt(ss / double(n - 1));
            }
        }
        for (const auto* f : same) mf.r2 += f->r2 / double(n);
        for (const auto* f : same)
            if (f->curve.size() != f0.curve.size()) mf.curve.clear();
        for (std::size_t i = 0; i < mf.curve.size(); ++i) {
            double sum = 0;
            for (const auto* f : same) sum += f->curve[i];
            mf.curve[i] = sum / double(n);
        }
        out.fits.push_back(std::move(mf));
    }
    return out;
}

StudyChart study_chart(const Study& study, const std::vector<PointSummary>& points, const std::string& fits_json,
                       const StudyFigureSpec& figure, const std::string& dir) {
    if (!figure.series.empty()) return series_chart(study, points, figure, dir);
    const json fits = json::parse(fits_json, nullptr, false);
    return scalar_chart(study, points, fits.is_object() ? fits : json::object(), figure);
}

}  // namespace packlab::render
