// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_SYNTH_PROCEDURAL_NOISE_H
#define SML_SYNTH_PROCEDURAL_NOISE_H

// Counter-based random values and smooth procedural noise. Every random value
// of the synthesizer is a pure function of (seed, stream, indices), never the
// state of a shared generator, so that threads may draw them in any order.

#include <Eigen/Core>

#include <cmath>
#include <cstdint>

namespace sml {
namespace synth {
namespace internal {

inline constexpr double pi = 3.14159265358979323846;

inline std::uint64_t splitmix64(std::uint64_t x)
{
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// A key derived from a parent key and an index (a stream, a view, a face...).
inline std::uint64_t hash_key(std::uint64_t key, std::uint64_t index)
{
  return splitmix64(key ^ splitmix64(index + 0x632BE59BD9B4E019ull));
}

inline std::uint64_t hash_key(std::uint64_t key, std::uint64_t a, std::uint64_t b)
{
  return hash_key(hash_key(key, a), b);
}

/// Uniform in [0, 1).
inline double to_unit(std::uint64_t h) { return double(h >> 11) * 0x1.0p-53; }

/// Uniform in [lo, hi).
inline double uniform(std::uint64_t key, std::uint64_t index, double lo, double hi)
{
  return lo + (hi - lo) * to_unit(hash_key(key, index));
}

/// Four values of zero mean and unit variance from one 64-bit hash (each the
/// sum of two independent 8-bit uniforms: triangular, close enough to a
/// Gaussian for classifier noise and much cheaper than Box-Muller per pixel).
inline void unit_noise4(std::uint64_t h, float out[4])
{
  // A uniform integer in 0..255 has variance (256^2 - 1) / 12; the sum of two has twice that.
  constexpr float scale = 1.0f / 104.5f; // 1 / sqrt(2 * (256^2 - 1) / 12)
  for (int c = 0; c < 4; ++c) {
    const int a = int((h >> (16 * c)) & 0xFF), b = int((h >> (16 * c + 8)) & 0xFF);
    out[c] = float(a + b - 255) * scale;
  }
}

/// Signed value in [-1, 1] attached to an integer lattice point.
inline double lattice_value(std::uint64_t key, std::int64_t x, std::int64_t y, std::int64_t z)
{
  const std::uint64_t h = hash_key(hash_key(key, std::uint64_t(x), std::uint64_t(y)), std::uint64_t(z));
  return 2.0 * to_unit(h) - 1.0;
}

/// Quintic fade: C2-continuous interpolation weights.
inline double fade(double t) { return t * t * t * (t * (t * 6.0 - 15.0) + 10.0); }

/// Value noise over 3D space, lattice spacing 1, values in [-1, 1]; standard
/// deviation 0.40 (measured over 1e6 random points).
inline double value_noise_3d(std::uint64_t key, const Eigen::Vector3d& p)
{
  const double fx = std::floor(p.x()), fy = std::floor(p.y()), fz = std::floor(p.z());
  const std::int64_t ix = std::int64_t(fx), iy = std::int64_t(fy), iz = std::int64_t(fz);
  const double tx = fade(p.x() - fx), ty = fade(p.y() - fy), tz = fade(p.z() - fz);
  double c[2][2];
  for (int dz = 0; dz < 2; ++dz)
    for (int dy = 0; dy < 2; ++dy) {
      const double a = lattice_value(key, ix, iy + dy, iz + dz);
      const double b = lattice_value(key, ix + 1, iy + dy, iz + dz);
      c[dz][dy] = a + (b - a) * tx;
    }
  const double y0 = c[0][0] + (c[0][1] - c[0][0]) * ty;
  const double y1 = c[1][0] + (c[1][1] - c[1][0]) * ty;
  return y0 + (y1 - y0) * tz;
}

/// Two octaves of value noise at `frequency` (1 / wavelength), rescaled to a
/// standard deviation of about 1.
inline double smooth_field_3d(std::uint64_t key, const Eigen::Vector3d& p, double frequency)
{
  const double n = value_noise_3d(hash_key(key, 0), p * frequency) +
                   0.5 * value_noise_3d(hash_key(key, 1), p * (2.03 * frequency) + Eigen::Vector3d(17.1, 3.7, 9.3));
  return n * (1.0 / 0.447); // 0.40 * sqrt(1 + 0.5^2): unit standard deviation (measured 1.00)
}

/// Smooth step from 0 (x <= a) to 1 (x >= b).
inline double smoothstep(double a, double b, double x)
{
  const double t = std::min(1.0, std::max(0.0, (x - a) / (b - a)));
  return t * t * (3.0 - 2.0 * t);
}

} // namespace internal
} // namespace synth
} // namespace sml

#endif // SML_SYNTH_PROCEDURAL_NOISE_H
