// The cell list's queries (cell_grid.hpp) against brute force: every pair within a gap and every
// sphere near a point, on random spheres in boxes of 1 to 8 cells per edge (where images of the
// neighbouring cells coincide below 3), with points on faces and just inside the far face.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "packlab/cell_grid.hpp"

using packlab::PeriodicBox;
using packlab::SphereGrid;

namespace {

struct Spheres {
    std::vector<double> x, y, z, r;
};

Spheres random_spheres(std::size_t n, double edge, unsigned seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    Spheres s;
    for (std::size_t i = 0; i < n; ++i) {
        double x = u(rng) * edge, y = u(rng) * edge, z = u(rng) * edge;
        if (i % 5 == 0) x = 0.0;
        if (i % 7 == 0) y = std::nextafter(edge, 0.0);
        s.x.push_back(x);
        s.y.push_back(y);
        s.z.push_back(z);
        s.r.push_back(0.3 + 0.7 * u(rng));
    }
    return s;
}

double distance(const PeriodicBox& box, double ax, double ay, double az, double bx, double by, double bz) {
    const double dx = box.image(ax - bx), dy = box.image(ay - by), dz = box.image(az - bz);
    return std::sqrt(dx * dx + dy * dy + dz * dz);
}

}  // namespace

TEST(CellGrid, PairsWithinAGapEqualBruteForce) {
    const double gap = 0.4;
    // Cells are 2 r_max + gap <= 2.4 wide: edges of 2.5 to 20 give 1 to 8 cells per edge.
    for (double edge : {2.5, 5.0, 7.3, 12.0, 20.0}) {
        const Spheres s = random_spheres(edge < 6 ? 40 : 400, edge, static_cast<unsigned>(edge * 10));
        const PeriodicBox box(edge);
        std::set<std::pair<int, int>> expected;
        for (std::size_t i = 0; i < s.x.size(); ++i)
            for (std::size_t j = i + 1; j < s.x.size(); ++j)
                if (distance(box, s.x[i], s.y[i], s.z[i], s.x[j], s.y[j], s.z[j]) < s.r[i] + s.r[j] + gap)
                    expected.insert({static_cast<int>(i), static_cast<int>(j)});
        const SphereGrid grid(box, s.x, s.y, s.z, s.r, gap);
        std::set<std::pair<int, int>> found;
        std::size_t visits = 0;
        grid.for_each_pair(gap, [&](std::int32_t a, std::int32_t b, double dx, double dy, double dz, double d) {
            ++visits;
            found.insert({std::min(a, b), std::max(a, b)});
            EXPECT_NEAR(d, std::sqrt(dx * dx + dy * dy + dz * dz), 1e-12);
            EXPECT_NEAR(d, distance(box, s.x[a], s.y[a], s.z[a], s.x[b], s.y[b], s.z[b]), 1e-12);
        });
        EXPECT_EQ(found, expected) << "edge " << edge << ", " << grid.grid().n << " cells per edge";
        EXPECT_EQ(visits, expected.size()) << "each pair once, edge " << edge;
        EXPECT_FALSE(expected.empty());
    }
}

TEST(CellGrid, SpheresNearAPointEqualBruteForce) {
    for (double edge : {2.5, 7.3, 20.0}) {
        const Spheres s = random_spheres(300, edge, 7);
        const PeriodicBox box(edge);
        const SphereGrid grid(box, s.x, s.y, s.z, s.r, 0.5);
        const double reach = 2.0 * 1.0 + 0.5;  // the largest the grid allows: 2 r_max + max_reach
        std::mt19937_64 rng(3);
        std::uniform_real_distribution<double> u(0.0, edge);
        for (int q = 0; q < 50; ++q) {
            const double px = q == 0 ? 0.0 : u(rng), py = u(rng), pz = q == 1 ? std::nextafter(edge, 0.0) : u(rng);
            std::set<int> expected, found;
            for (std::size_t j = 0; j < s.x.size(); ++j)
                if (distance(box, px, py, pz, s.x[j], s.y[j], s.z[j]) < reach) expected.insert(static_cast<int>(j));
            grid.for_each_near(px, py, pz, reach, [&](std::int32_t j, double d) {
                EXPECT_TRUE(found.insert(j).second) << "sphere " << j << " reported twice";
                EXPECT_LT(d, reach);
            });
            EXPECT_EQ(found, expected) << "edge " << edge << ", point " << q;
        }
    }
}
