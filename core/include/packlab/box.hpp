// The periodic cubic box [0, L)^3: exact wrapping and the minimum-image convention.
#pragma once
#include <cmath>

namespace packlab {

class PeriodicBox {
public:
    PeriodicBox() = default;
    explicit PeriodicBox(double edge) : m_edge(edge), m_half(0.5 * edge) {}

    double edge() const { return m_edge; }
    double volume() const { return m_edge * m_edge * m_edge; }

    // Map any finite coordinate into [0, L) in one step: fmod is exact in IEEE arithmetic, so a
    // particle at 1e6 L is wrapped exactly, not by a million rounded subtractions. For negative x
    // the one addition of L can round up to L; that case is folded to 0 to keep [0, L).
    double wrap(double x) const {
        double w = std::fmod(x, m_edge);
        if (w < 0.0) w += m_edge;
        if (w >= m_edge) w = 0.0;
        return w;
    }

    // Wrap a coordinate that moved by less than one box edge since it was last wrapped: the hot
    // loop's version (no division, no libm call).
    double wrap_near(double x) const {
        if (x >= m_edge) x -= m_edge;
        else if (x < 0.0) x += m_edge;
        return x;
    }

    // Minimum image of a difference of two wrapped coordinates (|dx| < L). Exactly antisymmetric:
    // image(-dx) == -image(dx), which makes pair forces cancel exactly (momentum conservation).
    double image(double dx) const {
        if (dx > m_half) dx -= m_edge;
        else if (dx < -m_half) dx += m_edge;
        return dx;
    }

private:
    double m_edge = 0.0;
    double m_half = 0.0;
};

}  // namespace packlab
