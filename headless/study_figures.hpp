// A study's figures: each [[figure]] of the study file drawn to DIR/figures/NAME.png at the end of
// `packlab study` (and of a --resume), from the aggregates, the fits and the runs' results.
#pragma once
#include <iosfwd>
#include <string>
#include <vector>

#include "packlab/study.hpp"
#include "packlab/study_results.hpp"

namespace packlab::headless {

struct StudyFigureOutcome {
    std::string name;
    std::string file;                // relative to the study folder: "figures/NAME.png"
    std::string caption;             // what is plotted, in words
    std::vector<std::string> notes;  // render::StudyChart::notes
    std::string error;               // why it could not be drawn ("" = drawn)
};

// Draws every figure (an old PNG of a figure that cannot be drawn now is removed, so the folder
// never shows a stale one); one that cannot be drawn is reported in its outcome and on `log`, and
// the others are drawn. `fits_json` is study.json's "fits" object.
std::vector<StudyFigureOutcome> write_study_figures(const Study& study, const std::vector<PointSummary>& points,
                                                    const std::string& fits_json, const std::string& dir,
                                                    std::ostream& log);

}  // namespace packlab::headless
