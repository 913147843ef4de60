// Particle state as struct-of-arrays, in reduced units. Rotational columns exist only when an
// effect asks for them (friction), so a frictionless scene allocates none.
#pragma once
#include <cstdint>
#include <vector>

namespace packlab {

struct State {
    std::vector<double> x, y, z;      // wrapped into [0, L)
    std::vector<double> vx, vy, vz;   // at the half step (leapfrog)
    std::vector<double> fx, fy, fz;   // total force of the last evaluation, damping included
    std::vector<double> radius, mass, inv_mass;
    std::vector<int> species;
    std::vector<std::int64_t> id;     // stable across reordering

    // Only with rotations (friction): angular velocity (half step) and torque.
    std::vector<double> wx, wy, wz, tx, ty, tz;

    std::size_t size() const { return x.size(); }
    bool has_rotation() const { return m_rotation; }

    void resize(std::size_t n);
    void enable_rotation();
    void add(std::int64_t stable_id, int species_index, double px, double py, double pz, double r, double m);
    // Reorder every column: new index k takes old index order[k].
    void permute(const std::vector<std::int32_t>& order);

private:
    bool m_rotation = false;
};

}  // namespace packlab
