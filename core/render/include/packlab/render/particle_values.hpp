// Per-particle quantities to colour by and to show for a picked particle: the one implementation
// both front ends (packlab render, packlab-gui) and the .vtp writer use. Besides the frame's own
// species and radius, they are what metric Results publish about themselves: every column of a
// per-particle series (first column "id", at most one row per particle; docs/plugins.md). No metric is
// known here by name: a plugin's per-particle series is offered exactly like a built-in one.
#pragma once
#include <string>
#include <vector>

#include "packlab/metric.hpp"

namespace packlab::render {

// A series of per-particle data for `frame`: first column "id", at least one other column, and
// from one row to one row per particle. A series may cover part of the packing (coordination's
// `contacts` has rows for its own species only): a particle without a row has no value, NaN in
// per_particle_column, which the views draw grey and leave out of the colour bar. Cheap (no look
// at the ids): per_particle_column checks that every row names a particle of the frame.
bool is_per_particle(const ResultSeries& series, const Frame& frame);

struct ParticleQuantity {
    std::string name;   // "species", "radius", or "METRIC/SERIES:COLUMN"
    std::string label;  // its colour-bar title: "species", "radius / r_S", "COLUMN (METRIC)"
};

// "species", "radius", then the columns of every per-particle series of `results`, in their order
// ("METRIC/SERIES:COLUMN"): the y columns its plot hints name (labelled by the line's label or the
// hints' y_label), or without hints every column but "id".
std::vector<ParticleQuantity> particle_quantities(const Frame& frame, const std::vector<Result>& results);

// The full name of `quantity` among `results`: "species", "radius" and "METRIC/SERIES:COLUMN" as
// they are; a bare "METRIC" is the first column its Result's first per-particle series offers,
// and "METRIC/SERIES" that series' first. UserError naming the choices for anything else.
std::string resolve_particle_quantity(const std::string& quantity, const Frame& frame,
                                      const std::vector<Result>& results);

// The colour-bar title of a resolved quantity: its ParticleQuantity::label among `results`.
std::string particle_quantity_label(const std::string& quantity, const Frame& frame,
                                    const std::vector<Result>& results);
// Without the results: "species", "radius / r_S", "COLUMN (METRIC)".
std::string particle_quantity_label(const std::string& quantity);

// Column `column` of a per-particle series in frame order, matched by id; NaN (no value) for a
// particle without a row. NumericalError "WHAT: ..." when a row names an id the frame does not
// have, or an id twice: the series is then about another packing.
std::vector<double> per_particle_column(const Frame& frame, const ResultSeries& series, std::size_t column,
                                        const std::string& what);

// The values of a quantity other than "species", frame order: radius (r / r_S), or the column of a
// per-particle series of `results` (resolve_particle_quantity's names). UserError for species (a
// category) or a quantity the results do not have.
std::vector<double> particle_values(const Frame& frame, const std::string& quantity,
                                    const std::vector<Result>& results);

}  // namespace packlab::render
