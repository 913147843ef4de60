// The void expansion method (Schenker et al. 2009, 2010; METHOD.md s.3) as a protocol.
#pragma once
#include "packlab/protocol.hpp"
#include "packlab/schema.hpp"

namespace packlab::protocols {

// The [protocol] keys; every paper parameter has the paper's Table 1 value as its default.
Schema vem_schema();

// Target coordination number interpolated between (0.40, 4.7) and random close packing
// (0.64, 6.0) (METHOD.md s.3, step 4).
double default_target_cn(double volume_fraction);

class Vem : public Protocol {
public:
    void run(ProtocolContext& context) override;
    // LAMMPS: in.vem and start.data; import reads final.data and vem_history.csv (vem_lammps.cpp).
    void export_to(const std::string& engine, ProtocolContext& context) override;
    void import_from(const std::string& engine, const std::string& from, ProtocolContext& context) override;
};

}  // namespace packlab::protocols
