// The study report: DIR/index.html after `packlab study` (and a --resume), tying the study's
// tables, fits, figures and runs to their provenance. Self-contained: relative links only.
#pragma once
#include <string>
#include <vector>

#include "packlab/study.hpp"
#include "packlab/study_results.hpp"
#include "study_figures.hpp"

namespace packlab::headless {

struct StudyReportInput {
    const Study* study = nullptr;
    const std::vector<PointSummary>* points = nullptr;
    std::string fits_json;                    // study.json's "fits" object
    std::vector<StudyFigureOutcome> figures;  // write_study_figures' outcomes
    std::string dir;                          // the study folder
    std::string command;                      // the command line that wrote the report
};

// Writes DIR/index.html (atomically) and returns its path: provenance (packlab version, the
// study file and base scene as recorded in DIR, seeds, date, command), every [[table]]'s CSV as an
// HTML table (whatever its columns), every fit's parameters with errors and R^2, every figure
// (or why it was not drawn) with its notes, and every run with its state, linked to its folder,
// its report (when it wrote one) and its log.
std::string write_study_report(const StudyReportInput& input);

}  // namespace packlab::headless
