// Each [[figure]]: its chart from core/render's study_charts, drawn offscreen to a PNG.
#include "study_figures.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <ostream>

#include "packlab/render/study_charts.hpp"
#include "render_command.hpp"

namespace fs = std::filesystem;

namespace packlab::headless {

namespace {

std::string caption_of(const StudyFigureSpec& f) {
    std::string where;
    for (const auto& [key, value] : f.where) where += fmt::format("{}{} = {}", where.empty() ? "" : ", ", key, value);
    std::string c = !f.series.empty()
                        ? fmt::format("{}: each point's mean over its seeds, error bars one sd", f.series)
                        : fmt::format("{}{}{} against {}{}: the mean over the seeds, error bars one sd",
                                      f.inverse_y ? "1/" : "", f.y, f.normalise == "max" ? " / its maximum" : "", f.x,
                                      f.by.empty() ? "" : ", one curve per " + f.by);
    if (!f.fit.empty()) c += fmt::format("; fit {}", f.fit);
    if (!f.where.empty()) c += fmt::format("; points with {}", where);
    return c;
}

}  // namespace

std::vector<StudyFigureOutcome> write_study_figures(const Study& study, const std::vector<PointSummary>& points,
                                                    const std::string& fits_json, const std::string& dir,
                                                    std::ostream& log) {
    std::vector<StudyFigureOutcome> out;
    if (study.figures.empty()) return out;
    std::error_code ec;
    fs::create_directories(fs::path(dir) / "figures", ec);
    for (const auto& f : study.figures) {
        StudyFigureOutcome o{f.name, "figures/" + f.name + ".png", caption_of(f), {}, ""};
        const fs::path png = fs::path(dir) / o.file;
        try {
            render::StudyChart chart = render::study_chart(study, points, fits_json, f, dir);
            o.notes = chart.notes;
            draw_chart_png(chart.curves, chart.options, f.width, f.height, png.string());
            log << fmt::format("study {}: figure {}\n", study.name, png.string());
        } catch (const std::exception& e) {
            o.error = e.what();
            fs::remove(png, ec);
            log << fmt::format("  warning: figure {} not drawn: {}\n", f.name, e.what());
        }
        for (const auto& n : o.notes) log << fmt::format("  warning: figure {}: {}\n", f.name, n);
        out.push_back(std::move(o));
    }
    return out;
}

}  // namespace packlab::headless
