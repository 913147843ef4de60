// Frames from packings, and result lookup.
#include "packlab/metric.hpp"

#include <cmath>
#include <fmt/format.h>

#include "packlab/box.hpp"
#include "packlab/error.hpp"

namespace packlab {

Frame frame_from_packing(const Packing& packing) {
    if (packing.particles.empty()) throw UserError("the packing has no particles to measure");
    if (!(packing.box_edge > 0) || !std::isfinite(packing.box_edge))
        throw UserError(fmt::format("the packing's box edge {} is not a positive number", packing.box_edge));
    Frame f;
    f.box_edge = packing.box_edge;
    f.species_names = packing.species_names;
    const PeriodicBox box(packing.box_edge);
    double sum = 0.0;
    std::size_t count = 0;
    for (const auto& p : packing.particles) {
        f.x.push_back(box.wrap(p.x));
        f.y.push_back(box.wrap(p.y));
        f.z.push_back(box.wrap(p.z));
        f.radius.push_back(p.radius);
        f.species.push_back(p.species);
        f.id.push_back(p.id);
        if (p.species == 0) {
            sum += p.radius;
            ++count;
        }
    }
    if (count == 0) {  // no particle of species 0: fall back to the mean over all
        for (double r : f.radius) sum += r;
        count = f.radius.size();
    }
    f.reference_radius = sum / static_cast<double>(count);
    return f;
}

const ResultScalar* Result::scalar(const std::string& name) const {
    for (const auto& s : scalars)
        if (s.name == name) return &s;
    return nullptr;
}

}  // namespace packlab
