// Portable randomness: every seeded result must be the same bit for bit on any platform and
// standard library, and std::uniform_real_distribution's algorithm is implementation-defined, so
// seeds are derived and doubles drawn only through these.
#pragma once

#include <cstdint>
#include <random>

namespace ortamp {

// The output function of splitmix64 (Stafford's "Mix13"): spreads any input over all 64 bits.
inline uint64_t splitmixFinalize(uint64_t x) {
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

inline uint64_t splitmix64(uint64_t x) { return splitmixFinalize(x + 0x9e3779b97f4a7c15ULL); }

// Uniform in [0, 1) from the top 53 bits of one draw.
inline double unitInterval(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

// Uniform in [-1, 1): the range of the agents' continuous actions.
inline double unitSymmetric(std::mt19937_64& rng) { return 2.0 * unitInterval(rng) - 1.0; }

}  // namespace ortamp
