// Counter-based random numbers: a value depends only on (seed, keys), never on call order, so a
// simulation gives the same noise however its queries are split across calls or threads.
#pragma once

#include <cmath>
#include <cstdint>

namespace vantage::sim {

inline std::uint64_t mix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

inline std::uint64_t hashKeys(std::uint64_t seed, std::uint64_t a, std::uint64_t b = 0,
                              std::uint64_t c = 0) {
  return mix64(mix64(mix64(mix64(seed) ^ a) ^ b) ^ c);
}

// Uniform in (0, 1).
inline double uniform01(std::uint64_t h) {
  return (static_cast<double>(h >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}

// Standard normal (Box–Muller on two hashes of the keys).
inline double gaussian(std::uint64_t seed, std::uint64_t a, std::uint64_t b = 0,
                       std::uint64_t c = 0) {
  const std::uint64_t h = hashKeys(seed, a, b, c);
  const double u1 = uniform01(h), u2 = uniform01(mix64(h));
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

// Two independent standard normals from one hash of the keys (both Box–Muller outputs): half
// the logarithms and one sincos for two values.
inline void gaussianPair(std::uint64_t seed, std::uint64_t a, std::uint64_t b, std::uint64_t c,
                         double& z0, double& z1) {
  const std::uint64_t h = hashKeys(seed, a, b, c);
  const double r = std::sqrt(-2.0 * std::log(uniform01(h)));
  double s, co;
  ::sincos(6.283185307179586 * uniform01(mix64(h)), &s, &co);
  z0 = r * co;
  z1 = r * s;
}

}  // namespace vantage::sim
