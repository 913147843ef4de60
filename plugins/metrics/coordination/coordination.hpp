// The coordination metric: contact numbers of one species, their distribution, and overlaps, by
// the one shared implementation packlab::coordination() (also the VEM stop criterion).
#pragma once
#include "packlab/metric.hpp"
#include "packlab/schema.hpp"

namespace packlab::metrics {

// Fewer contacts than d + 1 = 4 cannot hold a frictionless sphere in place in 3D (the forces
// cannot balance unless they span all directions), so such a particle is a rattler.
constexpr int rattler_contacts = 4;

class Coordination : public Metric {
public:
    static constexpr const char* name = "coordination";
    static constexpr const char* summary =
        "Coordination number of one species: pairs of that species whose centre distance is below "
        "r_i + r_j + tolerance d_S are contacts (other species are ignored, as if absent); the mean contact "
        "number with its standard error, the contact-number distribution, rattlers (< 4 contacts), and the "
        "mean and largest overlap r_i + r_j - d over d_S = 2 r_S. The same code as the VEM stop criterion.";
    // species, tolerance (register_metric reads them from here).
    static void parameters(Schema& schema);
    // species >= 0; tolerance >= 0 in units of d_S = 2 r_S: a pair counts as a contact when its
    // centre distance is below r_i + r_j + tolerance * d_S.
    Coordination(int species, double tolerance);
    explicit Coordination(const ParamSet& params);
    Result compute(const Frame& frame) const override;

private:
    int m_species;
    double m_tolerance;  // in d_S
};

}  // namespace packlab::metrics
