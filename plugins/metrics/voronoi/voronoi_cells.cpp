// Cell volumes from CGAL's periodic Delaunay / regular triangulation, by a signed decomposition of
// every cell into simplices built from the site and the dual (weighted circumcentre) points.
#include "voronoi_cells.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Periodic_3_Delaunay_triangulation_3.h>
#include <CGAL/Periodic_3_Delaunay_triangulation_traits_3.h>
#include <CGAL/Periodic_3_regular_triangulation_3.h>
#include <CGAL/Periodic_3_regular_triangulation_traits_3.h>
#include <CGAL/Periodic_3_triangulation_ds_cell_base_3.h>
#include <CGAL/Periodic_3_triangulation_ds_vertex_base_3.h>
#include <CGAL/Regular_triangulation_cell_base_3.h>
#include <CGAL/Regular_triangulation_vertex_base_3.h>
#include <CGAL/Triangulation_cell_base_3.h>
#include <CGAL/Triangulation_data_structure_3.h>
#include <CGAL/Triangulation_vertex_base_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <numeric>

#include "packlab/error.hpp"

namespace packlab::metrics {

namespace {

// Exact predicates (orientation, in-sphere, power tests are decided exactly), so the cospherical
// points of a lattice get a valid triangulation by symbolic perturbation. Constructions are not
// needed from CGAL: the dual points are computed below in double, in each tetrahedron's own frame.
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
constexpr std::size_t no_index = std::numeric_limits<std::size_t>::max();

using DelaunayTraits = CGAL::Periodic_3_Delaunay_triangulation_traits_3<Kernel>;
using DelaunayVb = CGAL::Triangulation_vertex_base_with_info_3<
    std::size_t, DelaunayTraits,
    CGAL::Triangulation_vertex_base_3<DelaunayTraits, CGAL::Periodic_3_triangulation_ds_vertex_base_3<>>>;
using DelaunayCb = CGAL::Triangulation_cell_base_3<DelaunayTraits, CGAL::Periodic_3_triangulation_ds_cell_base_3<>>;
using DelaunayTds = CGAL::Triangulation_data_structure_3<DelaunayVb, DelaunayCb>;
using Delaunay = CGAL::Periodic_3_Delaunay_triangulation_3<DelaunayTraits, DelaunayTds>;

using RegularTraits = CGAL::Periodic_3_regular_triangulation_traits_3<Kernel>;
using RegularVb = CGAL::Triangulation_vertex_base_with_info_3<
    std::size_t, RegularTraits,
    CGAL::Regular_triangulation_vertex_base_3<RegularTraits, CGAL::Periodic_3_triangulation_ds_vertex_base_3<>>>;
using RegularCb = CGAL::Regular_triangulation_cell_base_3<RegularTraits, CGAL::Periodic_3_triangulation_ds_cell_base_3<>>;
using RegularTds = CGAL::Triangulation_data_structure_3<RegularVb, RegularCb>;
using Regular = CGAL::Periodic_3_regular_triangulation_3<RegularTraits, RegularTds>;

struct V3 {
    double x = 0, y = 0, z = 0;
};
V3 operator-(const V3& a, const V3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
V3 operator+(const V3& a, const V3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
V3 operator*(double s, const V3& a) { return {s * a.x, s * a.y, s * a.z}; }
double dot(const V3& a, const V3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
V3 cross(const V3& a, const V3& b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
double triple(const V3& a, const V3& b, const V3& c) { return dot(a, cross(b, c)); }

// The orthocentres (weighted circumcentres) q of an edge, a triangle and a tetrahedron: the point
// of the simplex's affine hull with equal power |q - p_i|^2 - w_i to all its vertices (the ordinary
// circumcentre when the weights are equal). Solved relative to the first vertex a: for every other
// vertex i, 2 (p_i - a).(q - a) = |p_i - a|^2 + w_a - w_i.
V3 edge_orthocentre(const V3& a, double wa, const V3& b, double wb) {
    const V3 d = b - a;
    const double dd = dot(d, d);
    return a + ((dd + wa - wb) / (2.0 * dd)) * d;
}

V3 triangle_orthocentre_from(const V3& a, double wa, const V3& b, double wb, const V3& c, double wc) {
    // q - a = s e1 + t e2, with the 2x2 Gram system of the two edge vectors.
    const V3 e1 = b - a, e2 = c - a;
    const double g11 = dot(e1, e1), g12 = dot(e1, e2), g22 = dot(e2, e2);
    const double r1 = 0.5 * (g11 + wa - wb), r2 = 0.5 * (g22 + wa - wc);
    const double det = g11 * g22 - g12 * g12;
    const double s = (r1 * g22 - r2 * g12) / det, t = (g11 * r2 - g12 * r1) / det;
    return a + s * e1 + t * e2;
}

// The same point from any vertex; solved from the vertex opposite the longest edge (the largest
// angle), whose two edges are the shorter ones and far from parallel. From another vertex, a
// triangle with one very short edge (two centres 1e-12 r_S apart) gives two nearly parallel long
// edges, and their Gram determinant cancels to zero or noise.
V3 triangle_orthocentre(const V3& a, double wa, const V3& b, double wb, const V3& c, double wc) {
    const V3 ab = b - a, bc = c - b, ca = a - c;
    const double opposite_a = dot(bc, bc), opposite_b = dot(ca, ca), opposite_c = dot(ab, ab);
    if (opposite_b >= opposite_a && opposite_b >= opposite_c) return triangle_orthocentre_from(b, wb, c, wc, a, wa);
    if (opposite_c >= opposite_a && opposite_c >= opposite_b) return triangle_orthocentre_from(c, wc, a, wa, b, wb);
    return triangle_orthocentre_from(a, wa, b, wb, c, wc);
}

V3 tetrahedron_orthocentre_from(const V3& a, double wa, const V3& b, double wb, const V3& c, double wc, const V3& d,
                                double wd) {
    // Cramer's rule on the 3x3 system with rows u_i = p_i - a.
    const V3 u1 = b - a, u2 = c - a, u3 = d - a;
    const double b1 = dot(u1, u1) + wa - wb, b2 = dot(u2, u2) + wa - wc, b3 = dot(u3, u3) + wa - wd;
    const double det = triple(u1, u2, u3);
    return a + (0.5 / det) * (b1 * cross(u2, u3) + b2 * cross(u3, u1) + b3 * cross(u1, u2));
}

// The same point from any vertex; solved from an end of the shortest edge, so that no two rows of
// the system are long, nearly parallel edges to a close pair of centres (for the same reason as
// the triangle's).
V3 tetrahedron_orthocentre(const V3& a, double wa, const V3& b, double wb, const V3& c, double wc, const V3& d,
                           double wd) {
    const V3 ab = b - a, ac = c - a, ad = d - a, bc = c - b, bd = d - b, cd = d - c;
    const double shortest = std::min({dot(ab, ab), dot(ac, ac), dot(ad, ad), dot(bc, bc), dot(bd, bd), dot(cd, cd)});
    if (shortest == dot(ab, ab) || shortest == dot(ac, ac) || shortest == dot(ad, ad))
        return tetrahedron_orthocentre_from(a, wa, b, wb, c, wc, d, wd);
    if (shortest == dot(bc, bc) || shortest == dot(bd, bd)) return tetrahedron_orthocentre_from(b, wb, a, wa, c, wc, d, wd);
    return tetrahedron_orthocentre_from(c, wc, a, wa, b, wb, d, wd);
}

// The 24 flags (v, e, f, T) of a tetrahedron: the permutations (v, w, x, y) of its vertices, with
// edge {v, w}, face {v, w, x} (the face opposite y) and their parity.
struct Flag {
    int v, w, x, y;
    double parity;
};
std::array<Flag, 24> make_flags() {
    std::array<Flag, 24> flags{};
    std::array<int, 4> p{0, 1, 2, 3};
    std::size_t n = 0;
    do {
        int inversions = 0;
        for (int i = 0; i < 4; ++i)
            for (int j = i + 1; j < 4; ++j)
                if (p[i] > p[j]) ++inversions;
        flags[n++] = {p[0], p[1], p[2], p[3], inversions % 2 == 0 ? 1.0 : -1.0};
    } while (std::next_permutation(p.begin(), p.end()));
    return flags;
}

// Volumes are summed in fixed point: every share is rounded to a multiple of 2^-90 L^3 and added
// as a 128-bit integer. Integer addition is associative, so the totals do not depend on the order
// in which CGAL stores its cells (which follows memory addresses); the rounding, 1e-27 L^3, is far
// below that of the shares themselves. A share is refused beyond 2^20 L^3 (only a broken
// tetrahedron gives one), so sums of 2^16 of them stay within the 127 bits.
__extension__ typedef __int128 Fixed;
constexpr double fixed_scale = 0x1.0p90;

// Adds one tetrahedron's share to the cells of its four vertices. The power (or Voronoi) cell of
// v is the union, over the tetrahedra T around v, the edges e = {v, w} and faces f = {v, w, x} of T,
// of the simplices (p_v, q_e, q_f, q_T): the cell is the pyramid from the site over its facets,
// each facet (dual to e) is fanned from q_e over its edges (dual to f), and each of those is split
// at q_f into its halves towards the two tetrahedra sharing f. q_e lies on the facet's plane and
// q_f on the edge's line, so the decomposition holds with signed volumes even when a centre lies
// outside its simplex (obtuse tetrahedra, a site outside its own power cell); the sign is the
// orientation of (p_v, p_w, p_x, p_y): the flag's parity times `orientation` (+1 for CGAL's own,
// positively oriented vertex order). Cospherical points (lattices) only give pieces of zero volume.
void add_tetrahedron(const std::array<V3, 4>& p, const std::array<double, 4>& w, const std::array<std::size_t, 4>& idx,
                     double orientation, double unit_volume, std::vector<Fixed>& volume) {
    static const std::array<Flag, 24> flags = make_flags();
    const V3 qt = tetrahedron_orthocentre(p[0], w[0], p[1], w[1], p[2], w[2], p[3], w[3]);
    std::array<V3, 4> qf;  // qf[y]: the face opposite vertex y
    for (int y = 0; y < 4; ++y) {
        const int a = (y + 1) & 3, b = (y + 2) & 3, c = (y + 3) & 3;
        qf[y] = triangle_orthocentre(p[a], w[a], p[b], w[b], p[c], w[c]);
    }
    std::array<std::array<V3, 4>, 4> qe;
    for (int a = 0; a < 4; ++a)
        for (int b = a + 1; b < 4; ++b) qe[a][b] = qe[b][a] = edge_orthocentre(p[a], w[a], p[b], w[b]);
    std::array<double, 4> share{};
    for (const Flag& f : flags) {
        const V3& pv = p[f.v];
        share[f.v] += f.parity * triple(qe[f.v][f.w] - pv, qf[f.y] - pv, qt - pv);
    }
    for (int i = 0; i < 4; ++i) {
        const double scaled = orientation * share[i] / (6.0 * unit_volume) * fixed_scale;
        if (!(std::abs(scaled) < 0x1.0p110))
            throw NumericalError("voronoi: a degenerate tetrahedron gave a non-finite or huge cell share");
        volume[idx[i]] += static_cast<Fixed>(scaled);
    }
}

// Particle indices sorted by centre, for mapping CGAL's vertices back to particles and for
// finding coincident centres.
struct CentreIndex {
    const Frame* frame;
    std::vector<std::size_t> order;

    explicit CentreIndex(const Frame& f) : frame(&f), order(f.size()) {
        std::iota(order.begin(), order.end(), std::size_t{0});
        std::sort(order.begin(), order.end(), [&](std::size_t i, std::size_t j) { return less(i, j); });
        for (std::size_t k = 1; k < order.size(); ++k) {
            const std::size_t i = order[k - 1], j = order[k];
            if (!less(i, j))
                throw NumericalError(fmt::format(
                    "voronoi: particles {} and {} have the same centre ({}, {}, {}) m, so neither has a cell",
                    f.id.empty() ? i : static_cast<std::size_t>(f.id[i]), f.id.empty() ? j : static_cast<std::size_t>(f.id[j]),
                    f.x[i], f.y[i], f.z[i]));
        }
    }
    bool less(std::size_t i, std::size_t j) const {
        const Frame& f = *frame;
        if (f.x[i] != f.x[j]) return f.x[i] < f.x[j];
        if (f.y[i] != f.y[j]) return f.y[i] < f.y[j];
        return f.z[i] < f.z[j];
    }
    std::size_t find(double x, double y, double z) const {
        const Frame& f = *frame;
        auto it = std::lower_bound(order.begin(), order.end(), 0, [&](std::size_t i, int) {
            if (f.x[i] != x) return f.x[i] < x;
            if (f.y[i] != y) return f.y[i] < y;
            return f.z[i] < z;
        });
        if (it == order.end() || f.x[*it] != x || f.y[*it] != y || f.z[*it] != z) return no_index;
        return *it;
    }
};

// Builds the triangulation's cells' shares for any periodic triangulation type T; `weights` are
// the weights given to CGAL (all zero for Voronoi).
template <class T, class MakePoint>
CellVolumes accumulate(T& tr, const Frame& frame, const std::vector<double>& weights, MakePoint make_point,
                       std::size_t large_from) {
    const std::size_t n = frame.size();
    const double L = frame.box_edge;
    const CentreIndex index(frame);  // refuses coincident centres before CGAL sees them
    std::vector<typename T::Point> points;
    points.reserve(n);
    for (std::size_t i = 0; i < n; ++i) points.push_back(make_point(i));
    // CGAL's "large point set" start (36 dummy points, removed afterwards) skips building the first
    // points in the 27-sheeted covering: 5 - 40x faster for lattices and thousands of points. For a
    // few hundred points, whose triangulation often stays 27-sheeted anyway (the regular one needs
    // every orthosphere radius below L/8 to leave it), removing the dummies costs seconds, so
    // `large_from` is where the start pays (measured on this project's 2-core machine).
    tr.insert(points.begin(), points.end(), n >= large_from);

    std::vector<char> has_vertex(n, 0);
    for (auto v = tr.vertices_begin(); v != tr.vertices_end(); ++v) {
        if (tr.get_original_vertex(v) != typename T::Vertex_handle(v)) continue;  // a 27-sheeted copy
        const auto p = tr.construct_point(v->point());
        const std::size_t i = index.find(p.x(), p.y(), p.z());
        if (i == no_index)
            throw NumericalError(fmt::format("voronoi: CGAL returned a vertex at ({}, {}, {}) that is no particle's centre",
                                             p.x(), p.y(), p.z()));
        v->info() = i;
        has_vertex[i] = 1;
    }

    CellVolumes out;
    out.one_sheeted = tr.is_1_cover();
    std::vector<Fixed> fixed(n, 0);
    const double unit_volume = L * L * L;
    for (auto c = tr.cells_begin(); c != tr.cells_end(); ++c) {
        struct Corner {
            std::size_t idx;
            typename T::Offset off;
        };
        std::array<Corner, 4> corner;
        for (int k = 0; k < 4; ++k)
            corner[k] = {tr.get_original_vertex(c->vertex(k))->info(),
                         tr.periodic_point(c, k).second};  // the image of the original point this cell uses
        // A canonical vertex order (by particle, then image), so each tetrahedron's share is computed
        // the same way whichever vertex CGAL stores first; an odd reordering flips the orientation.
        const auto before = [](const Corner& a, const Corner& b) {
            if (a.idx != b.idx) return a.idx < b.idx;
            if (a.off.x() != b.off.x()) return a.off.x() < b.off.x();
            if (a.off.y() != b.off.y()) return a.off.y() < b.off.y();
            return a.off.z() < b.off.z();
        };
        double orientation = 1.0;
        for (int i = 1; i < 4; ++i)
            for (int j = i; j > 0 && before(corner[j], corner[j - 1]); --j) {
                std::swap(corner[j], corner[j - 1]);
                orientation = -orientation;
            }
        std::array<V3, 4> p;
        std::array<double, 4> w;
        std::array<std::size_t, 4> idx;
        // The tetrahedron in its own frame (origin at its first vertex): differences of wrapped
        // centres plus whole box edges, so no coordinate is larger than a few cell sizes.
        const Corner& o = corner[0];
        for (int k = 0; k < 4; ++k) {
            const Corner& q = corner[k];
            idx[k] = q.idx;
            w[k] = weights[q.idx];
            p[k] = {frame.x[q.idx] - frame.x[o.idx] + (q.off.x() - o.off.x()) * L,
                    frame.y[q.idx] - frame.y[o.idx] + (q.off.y() - o.off.y()) * L,
                    frame.z[q.idx] - frame.z[o.idx] + (q.off.z() - o.off.z()) * L};
        }
        add_tetrahedron(p, w, idx, orientation, unit_volume, fixed);
    }
    out.volume.resize(n);
    for (std::size_t i = 0; i < n; ++i) out.volume[i] = static_cast<double>(fixed[i]) / fixed_scale * unit_volume;
    if (!out.one_sheeted) {
        // The 27-sheeted covering triangulates the 3L torus: each particle has 27 copies, each with
        // the same cell, and all their shares were added to the original.
        const auto sheets = tr.number_of_sheets();
        const double copies = static_cast<double>(sheets[0] * sheets[1] * sheets[2]);
        for (double& v : out.volume) v /= copies;
    }
    for (std::size_t i = 0; i < n; ++i)
        if (!has_vertex[i]) ++out.hidden;
    return out;
}

}  // namespace

Tessellation tessellation_from_name(const std::string& name) {
    if (name == "auto") return Tessellation::automatic;
    if (name == "voronoi") return Tessellation::voronoi;
    if (name == "radical") return Tessellation::radical;
    throw UserError(fmt::format("voronoi: tessellation '{}' is unknown; allowed: auto, voronoi, radical", name));
}

std::string to_string(Tessellation tessellation) {
    switch (tessellation) {
        case Tessellation::automatic: return "auto";
        case Tessellation::voronoi: return "voronoi";
        case Tessellation::radical: return "radical";
    }
    return "?";
}

Tessellation resolve_tessellation(const Frame& frame, Tessellation requested) {
    if (requested != Tessellation::automatic) return requested;
    if (frame.radius.empty()) return Tessellation::voronoi;
    const auto [lo, hi] = std::minmax_element(frame.radius.begin(), frame.radius.end());
    return (*hi - *lo <= 1e-12 * *hi) ? Tessellation::voronoi : Tessellation::radical;
}

CellVolumes tessellate(const Frame& frame, Tessellation requested) {
    const std::size_t n = frame.size();
    const double L = frame.box_edge;
    if (n == 0) throw UserError("voronoi: the frame has no particles");
    if (!(L > 0) || !std::isfinite(L)) throw UserError(fmt::format("voronoi: the box edge {} m is not positive", L));
    if (frame.y.size() != n || frame.z.size() != n || frame.radius.size() != n)
        throw std::logic_error("voronoi: the frame's columns differ in length");
    for (std::size_t i = 0; i < n; ++i)
        if (!(frame.x[i] >= 0 && frame.x[i] < L && frame.y[i] >= 0 && frame.y[i] < L && frame.z[i] >= 0 &&
              frame.z[i] < L))
            throw UserError(fmt::format("voronoi: particle {} at ({}, {}, {}) m is outside the box [0, {})^3", i,
                                        frame.x[i], frame.y[i], frame.z[i], L));
    const Tessellation used = resolve_tessellation(frame, requested);
    const typename Kernel::Iso_cuboid_3 domain(0, 0, 0, L, L, L);
    std::vector<double> weights(n, 0.0);
    CellVolumes out;
    if (used == Tessellation::voronoi) {
        Delaunay tr(domain);
        out = accumulate(
            tr, frame, weights, [&](std::size_t i) { return Delaunay::Point(frame.x[i], frame.y[i], frame.z[i]); }, 100);
    } else {
        // Power distance |x - c_i|^2 - r_i^2; subtracting r_min^2 from every weight moves no
        // radical plane and keeps the weights within CGAL's bound 0 <= w < L^2/64.
        const double r_min = *std::min_element(frame.radius.begin(), frame.radius.end());
        double w_max = 0.0;
        for (std::size_t i = 0; i < n; ++i) {
            weights[i] = frame.radius[i] * frame.radius[i] - r_min * r_min;
            w_max = std::max(w_max, weights[i]);
        }
        if (!(w_max < L * L / 64.0))
            throw UserError(fmt::format(
                "voronoi: the radical tessellation needs r_max^2 - r_min^2 < L^2/64 (CGAL's periodic regular "
                "triangulation), here {:.6g} m^2 >= {:.6g} m^2; use a larger box or tessellation = \"voronoi\"",
                w_max, L * L / 64.0));
        Regular tr(domain);
        out = accumulate(tr, frame, weights, [&](std::size_t i) {
            return Regular::Weighted_point(Regular::Bare_point(frame.x[i], frame.y[i], frame.z[i]), weights[i]);
        }, 300);
    }
    out.used = used;
    for (double v : out.volume)
        if (!std::isfinite(v))
            throw NumericalError("voronoi: a cell volume is not finite (a degenerate tetrahedron in the triangulation)");
    return out;
}

std::vector<double> cell_volumes(const Frame& frame, Tessellation requested) {
    return tessellate(frame, requested).volume;
}

}  // namespace packlab::metrics
