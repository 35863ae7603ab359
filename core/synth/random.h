// Counter-based random numbers: a value is a pure function of (seed, keys),
// so frames come out bit-identical whatever the thread count or order, and
// on every standard library (std::normal_distribution is not portable).
#pragma once

#include <cmath>
#include <cstdint>

namespace facet::synth {

// SplitMix64 finaliser: a good 64-bit mix.
inline uint64_t mix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}
inline uint64_t hash(uint64_t a, uint64_t b) { return mix64(a ^ mix64(b)); }
inline uint64_t hash(uint64_t a, uint64_t b, uint64_t c) { return hash(hash(a, b), c); }

// Uniform in [0, 1).
inline double uniform01(uint64_t h) { return double(h >> 11) * (1.0 / 9007199254740992.0); }
inline float uniform01f(uint64_t h) { return float(h >> 40) * (1.0f / 16777216.0f); }

// Standard normal from one hash (Box-Muller on two 32-bit halves).
inline float gaussian(uint64_t h) {
  const float u1 = (float((h >> 40) & 0xffffff) + 0.5f) * (1.0f / 16777216.0f);
  const float u2 = float((h >> 8) & 0xffffff) * (1.0f / 16777216.0f);
  return std::sqrt(-2.f * std::log(u1)) * std::cos(6.2831853f * u2);
}

// Approximately standard normal, cheaper than Box-Muller: the sum of four
// 16-bit uniforms (Irwin-Hall, scaled to unit variance). Tails
// stop at 3.46 sigma, which sensor noise does not miss.
inline float gaussianFast(uint64_t h) {
  const float s = float(h & 0xffff) + float((h >> 16) & 0xffff) + float((h >> 32) & 0xffff) + float(h >> 48);
  return (s * (1.0f / 65536.0f) - 2.0f) * 1.7320508f;
}

// A fast 32-bit lattice hash for procedural textures.
inline uint32_t hash32(uint32_t x, uint32_t y, uint32_t seed) {
  uint32_t h = x * 0x8da6b343u ^ y * 0xd8163841u ^ seed * 0xcb1ab31fu;
  h ^= h >> 16;
  h *= 0x7feb352du;
  h ^= h >> 15;
  h *= 0x846ca68bu;
  h ^= h >> 16;
  return h;
}

// A sequential generator for scene layout (rooms, furniture).
class Rng {
 public:
  explicit Rng(uint64_t seed) : state_(mix64(seed)) {}
  uint64_t next() { return state_ = mix64(state_); }
  double uniform() { return uniform01(next()); }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  int integer(int lo, int hi_inclusive) { return lo + int(next() % uint64_t(hi_inclusive - lo + 1)); }
  bool chance(double p) { return uniform() < p; }
  float normal() { return gaussian(next()); }

 private:
  uint64_t state_;
};

}  // namespace facet::synth
