// Contact numbers and overlaps of one species (issue 4), as the plugin packlab.coordination: a thin
// wrapper that turns a Frame into a State and calls packlab::coordination().
#include "coordination.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "packlab/box.hpp"
#include "packlab/coordination.hpp"
#include "packlab/error.hpp"
#include "packlab/frame_units.hpp"
#include "packlab/register_metric.hpp"
#include "packlab/state.hpp"

namespace packlab::metrics {

namespace {

// The Frame (SI) as a State in reduced units (lengths over r_S), the units State and the shared
// coordination() work in. Only positions, radii, species and ids are filled: coordination()
// reads nothing else. Centres are wrapped again because the cell list and the minimum image need
// [0, L), and a hand-built Frame may not honour it.
State state_from_frame(const Frame& frame, const FrameUnits& units) {
    const PeriodicBox box(units.to_r_s(frame.box_edge));
    State s;
    const std::size_t n = frame.size();
    if (frame.y.size() != n || frame.z.size() != n || frame.radius.size() != n || frame.species.size() != n)
        throw UserError("coordination: the frame's columns (x, y, z, radius, species) differ in length");
    s.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        if (!std::isfinite(frame.x[i]) || !std::isfinite(frame.y[i]) || !std::isfinite(frame.z[i]))
            throw UserError(fmt::format("coordination: particle {} has a non-finite centre ({}, {}, {})", i,
                                        frame.x[i], frame.y[i], frame.z[i]));
        if (!(frame.radius[i] > 0) || !std::isfinite(frame.radius[i]))
            throw UserError(fmt::format("coordination: particle {} has radius {}, not a positive number", i,
                                        frame.radius[i]));
        s.x[i] = box.wrap(units.to_r_s(frame.x[i]));
        s.y[i] = box.wrap(units.to_r_s(frame.y[i]));
        s.z[i] = box.wrap(units.to_r_s(frame.z[i]));
        s.radius[i] = units.to_r_s(frame.radius[i]);
        s.mass[i] = s.inv_mass[i] = 1.0;
        s.species[i] = frame.species[i];
        s.id[i] = i < frame.id.size() ? frame.id[i] : static_cast<std::int64_t>(i) + 1;
    }
    return s;
}

// A hand-built ParamSet bypasses the schema's range check: refuse what an int cannot hold.
int to_int(std::int64_t value, const char* name) {
    if (value < -1000000 || value > 1000000)
        throw UserError(fmt::format("coordination: '{}' = {} is out of range", name, value));
    return static_cast<int>(value);
}

}  // namespace

void Coordination::parameters(Schema& s) {
    s.add(integer_param("species", 0, "the species whose contacts are counted (0-based index)", 0));
    s.add(real_param("tolerance", 0.0, "d_S",
                     "contact tolerance: a gap smaller than this (in d_S = 2 r_S) still counts as a contact; "
                     "0 = only overlapping pairs",
                     0.0));
}

Coordination::Coordination(int species, double tolerance) : m_species(species), m_tolerance(tolerance) {
    if (species < 0)
        throw UserError(fmt::format("coordination: 'species' = {} is out of range: allowed species >= 0", species));
    if (!(tolerance >= 0) || !std::isfinite(tolerance))
        throw UserError(fmt::format("coordination: 'tolerance' = {} is out of range: allowed tolerance >= 0",
                                    tolerance));
}

Coordination::Coordination(const ParamSet& params)
    : Coordination(to_int(params.integer("species"), "species"), params.real("tolerance")) {}

Result Coordination::compute(const Frame& frame) const {
    const FrameUnits units(frame, name);
    if (!(frame.box_edge > 0) || !std::isfinite(frame.box_edge))
        throw UserError(fmt::format("coordination: the box edge {} is not a positive number", frame.box_edge));
    const State state = state_from_frame(frame, units);
    const PeriodicBox box(units.to_r_s(frame.box_edge));

    double rmax = 0.0;
    std::set<int> present;
    for (std::size_t i = 0; i < state.size(); ++i) {
        present.insert(state.species[i]);
        if (state.species[i] == m_species) rmax = std::max(rmax, state.radius[i]);
    }
    if (!present.count(m_species)) {
        std::string list;
        for (int s : present) list += (list.empty() ? "" : ", ") + std::to_string(s);
        throw UserError(fmt::format("coordination: no particle of species {} in the packing (species present: {})",
                                    m_species, list));
    }

    // Reduced units: lengths in r_S, so d_S = 2 and the tolerance in d_S is twice that in r_S.
    const double tolerance = 2.0 * m_tolerance;
    const CoordinationResult c = coordination(state, box, m_species, tolerance, 2.0);

    Result r;
    r.metric = name;
    // Beyond half the box a pair can touch through two periodic images at once; the minimum image
    // counts one contact.
    if (2.0 * rmax + tolerance > 0.5 * box.edge())
        r.warnings.push_back(fmt::format(
            "the contact reach 2 r_max + tolerance = {:.4g} d_S exceeds half the box edge ({:.4g} d_S): a pair in "
            "contact through several periodic images counts once",
            0.5 * (2.0 * rmax + tolerance), 0.25 * box.edge()));

    // Standard error of the mean of the per-particle contact numbers, the sample variance taken
    // from exact integer sums (a lattice gives exactly 0). Neighbours' contact numbers are
    // correlated (each contact counts at both ends); this treats them as independent: an estimate.
    std::int64_t s1 = 0, s2 = 0, isolated = 0, rattlers = 0;
    for (std::int64_t z : c.per_particle) {
        s1 += z;
        s2 += z * z;
        if (z == 0) ++isolated;
        if (z < rattler_contacts) ++rattlers;
    }
    const auto n = static_cast<double>(c.particles);
    const double variance =
        c.particles > 1 ? static_cast<double>(c.particles * s2 - s1 * s1) / (n * (n - 1)) : 0.0;
    const double cn_error = std::sqrt(variance / n);
    if (!std::isfinite(c.mean_cn) || !std::isfinite(cn_error) || !std::isfinite(c.mean_overlap) ||
        !std::isfinite(c.max_overlap))
        throw NumericalError("coordination: the contact statistics are not finite");

    const std::string which = fmt::format("species {}, tolerance {} d_S", m_species, m_tolerance);
    r.scalars.push_back({"cn", c.mean_cn, cn_error, "1",
                         "mean coordination number 2 contacts / particles (" + which +
                             "); error: standard error of the mean of the per-particle contact numbers "
                             "(sample std / sqrt(particles), correlations between neighbours ignored; 0 for one particle)"});
    r.scalars.push_back({"mean_overlap", c.mean_overlap, 0.0, "d_S",
                         "mean of r_i + r_j - d over the contacts that really overlap (d < r_i + r_j), in units of "
                         "d_S = 2 r_S; 0 when none overlaps; error not estimated"});
    r.scalars.push_back({"max_overlap", c.max_overlap, 0.0, "d_S",
                         "largest overlap r_i + r_j - d, in units of d_S = 2 r_S; exact"});
    r.scalars.push_back({"contacts", static_cast<double>(c.contacts), 0.0, "1",
                         "pairs of the species in contact, each counted once; exact"});
    r.scalars.push_back({"particles", n, 0.0, "1", "particles of the species; exact"});
    r.scalars.push_back({"rattlers", static_cast<double>(rattlers), 0.0, "1",
                         fmt::format("particles with fewer than {} contacts (d + 1 in 3D: too few for a frictionless "
                                     "sphere to be held in place), isolated ones included; exact",
                                     rattler_contacts)});
    r.scalars.push_back({"isolated", static_cast<double>(isolated), 0.0, "1",
                         "particles with no contact at all; exact"});

    ResultSeries dist;
    dist.name = "distribution";
    dist.columns = {"z", "count", "fraction"};
    dist.doc = "contact-number distribution: particles of the species with z contacts, and their fraction";
    for (std::size_t z = 0; z < c.histogram.size(); ++z)
        dist.rows.push_back({static_cast<double>(z), static_cast<double>(c.histogram[z]),
                             static_cast<double>(c.histogram[z]) / n});
    dist.plot.x = "z";
    dist.plot.y = {{"fraction", "", /*points*/ true, /*line*/ true, /*right_axis*/ false, ""}};
    dist.plot.title = "Coordination number";
    dist.plot.x_label = "z";
    dist.plot.y_label = "fraction";
    dist.plot.headline = true;
    r.series.push_back(std::move(dist));

    // Each particle's contact number by id: a per-particle series (first column id), which the
    // viewers offer for colouring. One row per particle of the species, so it covers the whole
    // packing when that species is all of it.
    ResultSeries contacts;
    contacts.name = "contacts";
    contacts.columns = {"id", "contacts"};
    contacts.doc = "contact number of each particle of the species (" + which + "), by particle id";
    for (std::size_t i = 0, k = 0; i < state.size(); ++i)
        if (state.species[i] == m_species)
            contacts.rows.push_back({static_cast<double>(state.id[i]), static_cast<double>(c.per_particle[k++])});
    contacts.plot.x = "id";
    contacts.plot.y = {{"contacts", "", /*points*/ true, /*line*/ false, /*right_axis*/ false, ""}};
    contacts.plot.title = "Contact number per particle";
    contacts.plot.x_label = "particle id";
    contacts.plot.y_label = "contacts";
    r.series.push_back(std::move(contacts));
    return r;
}

}  // namespace packlab::metrics

PACKLAB_METRIC_PLUGIN(packlab::metrics::Coordination, "packlab.coordination", "1.0.0",
                      "coordination number, contact-number distribution and overlaps of one species")
