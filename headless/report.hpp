// The run report: after `packlab run`, a slice of the final packing, a chart per metric (and the
// VEM history) and an index.html tying them to the numbers and the provenance.
#pragma once
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "packlab/metric.hpp"
#include "packlab/packing.hpp"

namespace packlab::headless {

struct ReportInput {
    std::string out_dir;
    std::string scene_path, scene_name;
    std::uint64_t seed = 0;            // the scene's, shown when OUT/run.json gives none
    std::vector<std::string> plugins;  // "id version" of the loaded plugins, when run.json gives none
    const Packing* packing = nullptr;  // the packing the run made
    std::vector<Result> results;       // the scene's metrics (may be empty)
    int slice_size = 1024;             // slice.png edge, pixels
    int chart_width = 800, chart_height = 600;
};

// Writes OUT/slice.png (when the run made a non-empty packing), OUT/<metric>_<series>.png per metric (its
// headline series, render::headline_series), OUT/vem_history.png when
// OUT/history.csv exists, and OUT/index.html (last, atomically). Every image is attempted; the page
// notes any that failed. Returns the files written. Throws (UserError or another std::exception)
// after writing what it could when any image failed; the caller's data outputs stay untouched.
std::vector<std::string> write_run_report(const ReportInput& input, std::ostream& log);

// HTML text with & < > " escaped.
std::string html_escape(const std::string& text);

// An HTML page's opening up to <body>: doctype, charset, the title and the reports' own style
// sheet inline (a report folder is self-contained: no links to anywhere).
std::string html_page_head(const std::string& title);

// "1.234 &plusmn; 0.005" (HTML), the value rounded to the error's precision when there is an error
// (> 0 and finite), else "1.234"; "n/a" for a non-finite value.
std::string value_with_error(double value, double error);

}  // namespace packlab::headless
