// A study: one base scene run over the product of swept values and seeds (the paper's Table 2
// and 3 are studies over N_V and Phi_S). This file reads and expands a study file; running it is
// the front end's (`packlab study`), aggregating its runs is study_results.hpp's.
//
//   [study]
//   name = "paper"
//   scene = "../scenes/paper/base.toml"   # relative to the study file
//   seeds = [1, 2, 3]
//   reference = "paper_reference.toml"    # optional: published values to compare with (study_reference.hpp)
//   [sweep]
//   "protocol.n_void" = [1000, 2000]
//   "protocol.volume_fraction" = [0.40, 0.45]
//   [[sweep.except]]                      # points of the product to skip
//   "protocol.volume_fraction" = 0.45
//   "protocol.n_void" = 2000
//   [[points]]                            # explicit points, besides (or instead of) the product
//   "protocol.n_void" = 500
//   "protocol.volume_fraction" = 0.60
//   [[fit]]                               # fits over the points' means (study_results.hpp)
//   name = "k_vs_n_void"
//   model = "inverse_k_law"               # line | inverse_k_law | a_extremes
//   x = "protocol.n_void"                 # a swept key, or an aggregated scalar
//   y = "voronoi.k"                       # an aggregated scalar ("METRIC.NAME", "PROTOCOL.NAME")
//   by = "protocol.volume_fraction"       # optional: one fit per value of this swept key
//   [[table]]                             # DIR/NAME.csv: one row per point (study_results.hpp)
//   name = "table2"
//   rows = "protocol.n_void"              # the key whose value heads each row (sorted by it)
//   where = {"protocol.volume_fraction" = 0.40}   # optional: only the points with these values
//   columns = ["pore_size.a", "voronoi.k"]
//   [[figure]]                            # DIR/figures/NAME.png (drawn by the front end)
//   name = "fig6"
//   x = "protocol.n_void"                 # scalars over the points: x against y, a curve per `by`
//   y = "voronoi.k"
//   inverse_y = true                      # optional: 1/y;  normalise = "max": y / max(y) per curve
//   by = "protocol.volume_fraction"       # optional
//   fit = "k_vs_n_void"                   # optional: that [[fit]]'s curves drawn over the points
//   # or: series = "pore_size/exclusion_probability" (a curve per point, mean over the seeds)
//   where = {"protocol.volume_fraction" = 0.40}   # optional: only these points
//
// The study knows no metric: which scalars a fit relates or a table shows is the study file's to say.
#pragma once
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "packlab/registry.hpp"
#include "packlab/study_reference.hpp"

namespace packlab {

struct SweepPoint {
    // The point's values, "section.key" and the value as a TOML literal, in the study file's order.
    std::vector<std::pair<std::string, std::string>> values;
    std::string label;  // for folder names: "n_void=1000_volume_fraction=0.4"
};

// One [[fit]] of the study file.
struct StudyFitSpec {
    std::string name;
    std::string model;   // "line", "inverse_k_law" (y is k: the law is fitted to 1/y), "a_extremes"
    std::string x, y;
    std::string by;      // "" = one fit over every point
    bool inverse_y = false;  // line only: fit 1/y (Fig. 5's 1/k against a)
};

// One [[table]] of the study file.
struct StudyTableSpec {
    std::string name;
    std::string rows;
    std::vector<std::pair<std::string, std::string>> where;  // key, TOML literal
    std::vector<std::string> columns;
};

// One [[figure]] of the study file: DIR/figures/NAME.png. Either scalars over the points (x and y)
// or a metric's series (series); error bars are the seeds' standard deviation.
struct StudyFigureSpec {
    std::string name;
    std::string title;         // "" = made from what is plotted
    // Scalars: x (a swept key or an aggregated scalar) against y (an aggregated scalar), one curve
    // per value of `by` ("" = one curve).
    std::string x, y, by;
    bool inverse_y = false;    // plot 1/y, sd propagated to first order as the fits do
    std::string normalise;     // "" or "max": each curve (and its fit) divided by the curve's largest y
    std::string fit;           // "" or a [[fit]] of the same x, y (and by): its fitted curves drawn too
    bool log_x = false, log_y = false;
    // A series: "METRIC/SERIES" of each run's results, one curve per point, mean over its seeds.
    std::string series;
    std::vector<std::pair<std::string, std::string>> where;  // only the points with these values
    int width = 800, height = 600;
    int line = 0;              // the [[figure]]'s line in the study file, for messages
};

struct StudyRun {
    std::size_t point = 0;     // index into Study::points
    std::int64_t seed = 0;
    std::string folder;        // relative to the study's folder: "runs/<label>-s<seed>"
    std::vector<std::string> overrides;  // --set values: the point's, then the seed's
};

struct Study {
    std::string path;        // the study file
    std::string name;
    std::string scene_path;  // the base scene, resolved against the study file's folder
    std::vector<std::int64_t> seeds;
    std::vector<std::string> keys;  // every swept key, in order of first appearance
    std::vector<SweepPoint> points;
    std::vector<StudyFitSpec> fits;
    std::vector<StudyTableSpec> tables;
    StudyReference reference;  // reference.path is "" when [study] names none
    std::vector<StudyFigureSpec> figures;
    // The seed keys set on every run: "scene.seed" always, "protocol.seed" when the scene's
    // protocol has one (the VEM's placement seed), so that each seed is a new realisation.
    std::vector<std::string> seed_keys = {"scene.seed"};

    std::vector<StudyRun> runs() const;  // points x seeds, point-major
};

// Reads and expands `path`. Structure errors (unknown keys, wrong types, an empty sweep, a
// missing scene) are UserErrors naming the file and line. With `registry`, every run's scene is
// then loaded with its overrides, so that a bad key or value is refused, naming the study file's
// line, before anything runs.
// `scene_path` and `reference_path`, when given, replace the file's [study] scene and reference
// (a study folder's recorded copies).
Study load_study(const std::string& path, const Registry* registry, const std::string& scene_path = "",
                 const std::string& reference_path = "");

}  // namespace packlab
