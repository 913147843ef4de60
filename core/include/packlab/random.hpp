// The one random stream type: a seeded 64-bit Mersenne twister with its own uniform mapping, so
// a seed gives the same numbers with any standard library.
#pragma once
#include <cstdint>
#include <random>

namespace packlab {

class Random {
public:
    explicit Random(std::uint64_t seed) : m_engine(seed) {}
    // Uniform in [0, 1) with 53 random bits.
    double uniform() { return static_cast<double>(m_engine() >> 11) * 0x1.0p-53; }
    double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
    std::uint64_t bits() { return m_engine(); }

private:
    std::mt19937_64 m_engine;
};

}  // namespace packlab
