// Struct-of-arrays particle storage: growth, optional rotational columns, and reordering.
#include "packlab/state.hpp"

namespace packlab {

namespace {
template <class T>
void permute_column(std::vector<T>& column, const std::vector<std::int32_t>& order) {
    if (column.empty()) return;
    std::vector<T> out(order.size());
    for (std::size_t k = 0; k < order.size(); ++k) out[k] = column[order[k]];
    column.swap(out);
}
}  // namespace

void State::resize(std::size_t n) {
    for (auto* c : {&x, &y, &z, &vx, &vy, &vz, &fx, &fy, &fz, &radius, &mass, &inv_mass}) c->resize(n, 0.0);
    species.resize(n, 0);
    id.resize(n, 0);
    if (m_rotation)
        for (auto* c : {&wx, &wy, &wz, &tx, &ty, &tz}) c->resize(n, 0.0);
}

void State::enable_rotation() {
    m_rotation = true;
    for (auto* c : {&wx, &wy, &wz, &tx, &ty, &tz}) c->resize(size(), 0.0);
}

void State::add(std::int64_t stable_id, int species_index, double px, double py, double pz, double r, double m) {
    const std::size_t i = size();
    resize(i + 1);
    id[i] = stable_id;
    species[i] = species_index;
    x[i] = px; y[i] = py; z[i] = pz;
    radius[i] = r;
    mass[i] = m;
    inv_mass[i] = 1.0 / m;
}

void State::permute(const std::vector<std::int32_t>& order) {
    for (auto* c : {&x, &y, &z, &vx, &vy, &vz, &fx, &fy, &fz, &radius, &mass, &inv_mass,
                    &wx, &wy, &wz, &tx, &ty, &tz})
        permute_column(*c, order);
    permute_column(species, order);
    permute_column(id, order);
}

}  // namespace packlab
