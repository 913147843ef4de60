// Published values a study is compared with (the paper's Tables 2 and 3), kept as data beside the
// study file, with the table each value comes from:
//
//   [reference]
//   source = "Schenker, Filser and Gauckler, Granular Matter 12 (2010)"   # who published them
//   [[value]]
//   table = "Table 2"                                 # where in the source
//   where = {"protocol.volume_fraction" = 0.40, "protocol.n_void" = 1000}   # the study point
//   "pore_size.a" = 0.605                              # scalars, by the study's names
//   "voronoi.k" = 2.46
//
// A study names its reference file in [study] reference = "..." (relative to the study file); its
// tables then gain, for each column with a published value, COLUMN_paper and COLUMN_vs_paper.
#pragma once
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace packlab {

struct ReferenceValue {
    std::vector<std::pair<std::string, std::string>> where;  // key, TOML literal (as SweepPoint::values)
    std::string scalar;  // "METRIC.NAME" or "PROTOCOL.NAME"
    double value = 0;
    std::string table;   // e.g. "Table 2"
    int line = 0;        // in the reference file
};

struct StudyReference {
    std::string path;    // "" = the study has none
    std::string source;
    std::vector<ReferenceValue> values;
};

// Reads a reference file. UserError naming the file and line for bad TOML, an unknown key, a
// [[value]] without table or where, a non-numeric or non-finite value, or the same scalar given
// twice for one point.
StudyReference load_study_reference(const std::string& path);

// The published value of `scalar` at a point (its values as in SweepPoint::values): the [[value]]
// whose every `where` pair the point has. nullptr when there is none.
const ReferenceValue* reference_value(const StudyReference& reference,
                                      const std::vector<std::pair<std::string, std::string>>& point,
                                      const std::string& scalar);

// Ours against the published value, with the seeds' spread as the yardstick. The published value
// is read as one more realisation of the same distribution, so the difference of our mean over n
// seeds and it has the standard deviation sd * sqrt(1 + 1/n); z is the difference in those units.
// z is unknown (nullopt) with fewer than two seeds or no spread. |z| > 2 is "beyond seed noise".
struct ReferenceComparison {
    double published = 0;
    std::optional<double> z;
    std::string verdict;  // "within seed noise (z = +0.8)", "beyond seed noise (z = -3.1)",
                          // "seed noise unknown (one seed)" or "... (no spread over the seeds)"
};
ReferenceComparison compare_with_reference(double published, double mean, double sd, std::size_t n);

}  // namespace packlab
