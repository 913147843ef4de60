// One packing open in the GUI: the frame, where it came from, its metric results and, for a run
// folder, the VEM history; per-particle values are computed once, when first asked for.
#pragma once
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "packlab/metric.hpp"
#include "packlab/registry.hpp"

namespace packlab::gui {

struct PackingDocument {
    std::string source;    // the file or run folder it was opened from
    std::string label;     // short name for lists and legends
    std::string packing_file;
    Frame frame;
    std::vector<Result> results;     // results.json of a run folder, or computed in the GUI
    std::optional<Result> history;   // a VEM run folder's history.csv
    std::map<std::string, std::vector<double>> values;  // by quantity (render/particle_values.hpp)

    // The per-particle values of `quantity` (not "species"), taken on first use: "radius", or a
    // column of a per-particle series of the results ("METRIC/SERIES:COLUMN", or the METRIC or
    // METRIC/SERIES shorthand; render::resolve_particle_quantity).
    const std::vector<double>& values_of(const std::string& quantity);
    // What can be coloured by: species, radius, and every column the results' per-particle series
    // offer (a series whose first column is "id" with one row per particle; any plugin may
    // report one: docs/plugins.md).
    std::vector<std::string> color_choices() const;
    // The colour-bar title of a quantity.
    std::string quantity_label(const std::string& quantity) const;
    // Adds or replaces the result of the same metric.
    void set_result(Result result);  // also forgets values taken from that metric's series
    const Result* result(const std::string& metric) const;
};

// Opens a packing file (every format the core reads, from its extension) or a run folder (its
// packing file, results.json and history.csv when present). Nothing is shared with an earlier
// document. Plain x y z r columns (*.xyzr, *.txt) carry no box: `box_edge` (m, > 0) gives it.
// UserError naming the file and the problem for anything missing or corrupt.
std::shared_ptr<PackingDocument> open_document(const std::string& path, double box_edge = 0.0);

// True for the plain-column formats, which need a box edge to be opened.
bool needs_box_edge(const std::string& path);

// A document for a packing made in memory (a running scene's snapshot or its final packing).
std::shared_ptr<PackingDocument> document_from_packing(const Packing& packing, std::string label, std::string source);

}  // namespace packlab::gui
