// Per-particle cell volumes of a periodic packing: the Voronoi tessellation (equal spheres) or the
// radical (Laguerre, power) tessellation (unequal spheres), from CGAL's periodic triangulations.
#pragma once
#include <cstddef>
#include <string>
#include <vector>

#include "packlab/metric.hpp"

namespace packlab::metrics {

// automatic: Voronoi when every radius is equal (within 1e-12 relative), radical otherwise.
enum class Tessellation { automatic, voronoi, radical };
Tessellation tessellation_from_name(const std::string& name);  // "auto", "voronoi", "radical"; UserError otherwise
std::string to_string(Tessellation tessellation);              // "auto", "voronoi", "radical"

struct CellVolumes {
    std::vector<double> volume;     // m^3, one per particle of the frame, in frame order
    Tessellation used = Tessellation::voronoi;  // never automatic
    std::size_t hidden = 0;         // radical only: particles whose power cell is empty (volume 0)
    bool one_sheeted = true;        // false: CGAL kept the 27-sheeted covering (few or clustered points)
};

// The tessellation `requested` resolves to for this frame (automatic -> voronoi or radical).
Tessellation resolve_tessellation(const Frame& frame, Tessellation requested);

// Cell volumes of every particle. The cells tile the periodic box, so the volumes sum to L^3 up
// to rounding. Throws NumericalError for two particles at the same centre (no cell is defined)
// and UserError when the radical tessellation cannot be built: CGAL's periodic regular
// triangulation needs weights w < L^2/64; we use w = r^2 - r_min^2 (the power diagram is unchanged
// by a common shift of the weights), so the condition is r_max^2 - r_min^2 < L^2/64.
CellVolumes tessellate(const Frame& frame, Tessellation requested);

// The volumes alone (the lattice and tiling checks use this; compute() cannot, because on a
// lattice every free volume is equal and k is undefined).
std::vector<double> cell_volumes(const Frame& frame, Tessellation requested);

}  // namespace packlab::metrics
