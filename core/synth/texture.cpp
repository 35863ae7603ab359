#include "core/synth/texture.h"

#include <cmath>

#include "core/synth/random.h"

namespace facet::synth {

namespace {

// Smooth value noise on a unit lattice, in [0, 1).
float valueNoise(float x, float y, uint32_t seed) {
  const float fx = std::floor(x), fy = std::floor(y);
  const int64_t ix = int64_t(fx), iy = int64_t(fy);
  const float tx = x - fx, ty = y - fy;
  const float sx = tx * tx * (3 - 2 * tx), sy = ty * ty * (3 - 2 * ty);
  auto lattice = [&](int64_t a, int64_t b) {
    return float(hash32(uint32_t(a), uint32_t(b), seed) >> 8) * (1.0f / 16777216.0f);
  };
  const float v00 = lattice(ix, iy), v10 = lattice(ix + 1, iy), v01 = lattice(ix, iy + 1), v11 = lattice(ix + 1, iy + 1);
  return (1 - sy) * ((1 - sx) * v00 + sx * v10) + sy * ((1 - sx) * v01 + sx * v11);
}

float fbm(float x, float y, uint32_t seed, int octaves) {
  float sum = 0, amp = 0.5f, norm = 0;
  for (int o = 0; o < octaves; ++o) {
    sum += amp * valueNoise(x, y, seed + 101u * o);
    norm += amp;
    x *= 2.03f, y *= 2.03f, amp *= 0.5f;
  }
  return sum / norm;
}

Eigen::Vector3f mixc(const Eigen::Vector3f& a, const Eigen::Vector3f& b, float t) { return a + (b - a) * t; }

}  // namespace

Eigen::Vector3f albedo(const Material& m, float u, float v) {
  const float s = std::max(1e-3f, m.scale_m);
  const float x = u / s, y = v / s;
  switch (m.pattern) {
    case Pattern::kPlain: {
      // Real paint is never perfectly uniform: a faint large-scale mottling.
      const float n = fbm(u * 1.5f, v * 1.5f, m.seed, 2);
      return m.base_rgb * (0.94f + 0.12f * n);
    }
    case Pattern::kStripes: {
      const float t = x - std::floor(x);
      const float stripe = t < 0.5f ? 0.f : 1.f;
      return mixc(m.base_rgb, m.second_rgb, stripe) * (0.96f + 0.08f * fbm(u * 4, v * 4, m.seed, 2));
    }
    case Pattern::kChecks: {
      const int cx = int(std::floor(x)), cy = int(std::floor(y));
      const bool odd = ((cx + cy) & 1) != 0;
      // Grout lines between tiles.
      const float gx = x - std::floor(x), gy = y - std::floor(y);
      const bool grout = gx < 0.03f || gy < 0.03f;
      Eigen::Vector3f c = odd ? m.second_rgb : m.base_rgb;
      c *= 0.93f + 0.14f * uniform01f(hash(m.seed, uint64_t(cx) * 977u, uint64_t(cy)));
      return grout ? Eigen::Vector3f(c * 0.55f) : c;
    }
    case Pattern::kWood: {
      // Rings distorted by noise, planks along u.
      const float plank = std::floor(y * 1.f);
      const float grain = fbm(x * 0.6f, y * 12.f + plank * 7.f, m.seed, 3);
      const float rings = 0.5f + 0.5f * std::sin(40.f * grain + plank * 2.3f);
      const float gap = (y - plank) < 0.04f ? 0.6f : 1.f;
      return mixc(m.base_rgb, m.second_rgb, rings * 0.8f) * gap;
    }
    case Pattern::kFabric: {
      const float wx = 0.5f + 0.5f * std::sin(x * 6.2831853f * 8.f);
      const float wy = 0.5f + 0.5f * std::sin(y * 6.2831853f * 8.f);
      const float weave = (int(std::floor(x * 16)) + int(std::floor(y * 16))) & 1 ? wx : wy;
      const float n = fbm(u * 8, v * 8, m.seed, 2);
      return mixc(m.base_rgb, m.second_rgb, 0.35f * weave + 0.3f * n);
    }
    case Pattern::kNoise: {
      const float n = fbm(x, y, m.seed, 3);
      return mixc(m.base_rgb, m.second_rgb, n);
    }
    case Pattern::kPicture: {
      // A frame (second colour) around blocks of colour picked from the seed.
      const float fx = x - std::floor(x), fy = y - std::floor(y);
      if (fx < 0.06f || fx > 0.94f || fy < 0.06f || fy > 0.94f) return m.second_rgb;
      const int bx = int(fx * 4), by = int(fy * 3);
      const uint64_t h = hash(m.seed, uint64_t(bx), uint64_t(by) + 17u * uint64_t(std::floor(x)));
      const Eigen::Vector3f c(uniform01f(h), uniform01f(mix64(h)), uniform01f(mix64(h + 1)));
      return mixc(m.base_rgb, c, 0.85f);
    }
  }
  return m.base_rgb;
}

}  // namespace facet::synth
