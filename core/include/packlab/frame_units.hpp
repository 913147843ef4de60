// For plugin authors: a Frame is in SI (metres); metrics report lengths in units of the reference
// radius r_S (Frame::reference_radius) or the reference diameter d_S = 2 r_S. These are the
// conversions both ways, with the check every metric needs before dividing by r_S.
//
//   const packlab::FrameUnits u(frame, "my_metric");   // UserError "my_metric: the reference radius ..."
//   double x = u.to_r_s(frame.x[i]);                     // m -> r / r_S
//   double gap = u.from_d_s(0.01);                       // 0.01 d_S -> m
#pragma once
#include <cmath>
#include <string>

#include <fmt/format.h>

#include "packlab/error.hpp"
#include "packlab/metric.hpp"

namespace packlab {

class FrameUnits {
public:
    // r_S in metres. UserError, naming `what`, unless it is positive and finite.
    explicit FrameUnits(double reference_radius, const std::string& what = "metric") : m_r_s(reference_radius) {
        if (!(reference_radius > 0) || !std::isfinite(reference_radius))
            throw UserError(fmt::format("{}: the reference radius r_S = {} is not a positive number", what,
                                        reference_radius));
    }
    explicit FrameUnits(const Frame& frame, const std::string& what = "metric")
        : FrameUnits(frame.reference_radius, what) {}

    double r_s() const { return m_r_s; }           // m
    double d_s() const { return 2.0 * m_r_s; }     // m
    double to_r_s(double metres) const { return metres / m_r_s; }
    double to_d_s(double metres) const { return metres / d_s(); }
    double from_r_s(double value) const { return value * m_r_s; }
    double from_d_s(double value) const { return value * d_s(); }

private:
    double m_r_s;
};

}  // namespace packlab
