// Reduced units: length r_S, mass m_S and stiffness k_n,S of the first species (METHOD.md s.2).
// Scenes and outputs are SI; the engine computes only in reduced units so that no quantity is
// near the limits of double precision (the paper's masses are ~1e-16 kg, its steps ~1e-10 s).
#pragma once
#include <cmath>

namespace packlab {

class UnitSystem {
public:
    UnitSystem() = default;
    // length [m], mass [kg], stiffness [N/m] of the reference species.
    UnitSystem(double length, double mass, double stiffness)
        : m_length(length), m_mass(mass), m_stiffness(stiffness), m_time(std::sqrt(mass / stiffness)) {}

    double length() const { return m_length; }
    double mass() const { return m_mass; }
    double stiffness() const { return m_stiffness; }
    double time() const { return m_time; }                    // sqrt(m_S / k_S) [s]
    double force() const { return m_stiffness * m_length; }   // [N]
    double energy() const { return m_stiffness * m_length * m_length; }  // [J]
    double velocity() const { return m_length / m_time; }     // [m/s]
    double density() const { return m_mass / (m_length * m_length * m_length); }  // [kg/m^3]
    double rate() const { return 1.0 / m_time; }              // [1/s], e.g. a damping rate

private:
    double m_length = 1.0, m_mass = 1.0, m_stiffness = 1.0, m_time = 1.0;
};

constexpr double pi = 3.14159265358979323846;
inline double sphere_volume(double r) { return 4.0 / 3.0 * pi * r * r * r; }

}  // namespace packlab
