// Per-particle quantities to colour by and to show for a picked particle: the one implementation
// both front ends (packlab render, packlab-gui) use.
#pragma once
#include <string>
#include <vector>

#include "packlab/metric.hpp"
#include "packlab/registry.hpp"

namespace packlab::render {

// The quantities a view can colour by: "species", "radius", "coordination", "voronoi".
const std::vector<std::string>& particle_quantity_names();

// The colour-bar title of a quantity ("radius / r_S", "contacts", "cell volume / mean").
// UserError naming the known quantities for any other name.
std::string particle_quantity_label(const std::string& quantity);

// Contact number of every particle with particles of its own species (strict overlap), frame order:
// the shared implementation of core/coordination.hpp.
std::vector<double> contact_numbers(const Frame& frame);

// Voronoi (or radical) cell volume over the mean cell volume, frame order, computed by the
// registry's "voronoi" metric plugin with its default parameters. UserError when no voronoi
// plugin is loaded; NumericalError when it gives no cell volumes.
std::vector<double> relative_cell_volumes(const Frame& frame, const Registry& registry);

// Column `column` of a per-particle series (first column "id", one row per particle) in frame
// order, matched by id. NumericalError "WHAT: no row for particle id N" when a particle has none.
std::vector<double> per_particle_column(const Frame& frame, const ResultSeries& series, std::size_t column,
                                        const std::string& what);

// The values of a quantity other than "species" (radius: r / r_S), frame order. `registry` is
// needed for "voronoi" only (may be null otherwise).
std::vector<double> particle_values(const Frame& frame, const std::string& quantity, const Registry* registry);

}  // namespace packlab::render
