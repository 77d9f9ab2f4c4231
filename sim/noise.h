#pragma once

#include <cmath>
#include <cstdint>

namespace uwsfm::sim {

// Stateless, seedable hashing: every random quantity of a simulated survey is a function of
// (seed, position or index), so results never depend on evaluation order or thread count.
inline std::uint64_t Hash(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;  // splitmix64
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

// One finalizer over a multiplicative combination: cheap enough for several calls per pixel.
inline std::uint64_t Hash(std::uint64_t seed, std::int64_t a, std::int64_t b) {
  return Hash(seed * 0xd1b54a32d192ed03ull ^ static_cast<std::uint64_t>(a) * 0x9e3779b97f4a7c15ull ^
              static_cast<std::uint64_t>(b) * 0xc2b2ae3d27d4eb4full);
}

// Uniform in [0, 1).
inline double HashToUnit(std::uint64_t h) { return (h >> 11) * (1.0 / 9007199254740992.0); }

// A standard normal from two hashes (Box-Muller).
inline double HashToNormal(std::uint64_t h) {
  const double u1 = HashToUnit(Hash(h)) + 1e-300, u2 = HashToUnit(Hash(h + 1));
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

// About standard normal (the sum of four uniforms from one hash, rescaled): for sensor noise,
// where a pixel needs three draws and Box-Muller's log and cosine would dominate.
inline double HashToApproxNormal(std::uint64_t h) {
  const double sum = static_cast<double>(h & 0xffff) + static_cast<double>((h >> 16) & 0xffff) +
                     static_cast<double>((h >> 32) & 0xffff) + static_cast<double>(h >> 48);
  return (sum / 65536.0 - 2.0) * 1.7320508075688772;  // variance of the sum: 4/12
}

// Value noise in [-1, 1] with a smooth (quintic) interpolation between lattice values.
inline double ValueNoise(std::uint64_t seed, double x, double y) {
  const double fx = std::floor(x), fy = std::floor(y);
  const std::int64_t ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy);
  const double tx = x - fx, ty = y - fy;
  const double sx = tx * tx * tx * (tx * (tx * 6 - 15) + 10), sy = ty * ty * ty * (ty * (ty * 6 - 15) + 10);
  const auto v = [&](std::int64_t dx, std::int64_t dy) { return 2.0 * HashToUnit(Hash(seed, ix + dx, iy + dy)) - 1.0; };
  const double a = v(0, 0) + sx * (v(1, 0) - v(0, 0));
  const double b = v(0, 1) + sx * (v(1, 1) - v(0, 1));
  return a + sy * (b - a);
}

// Fractal (fBm) value noise: octaves from `wavelength` down by halves, amplitudes by `gain`.
// The result stays within [-1, 1].
inline double FractalNoise(std::uint64_t seed, double x, double y, double wavelength, int octaves, double gain = 0.5) {
  double sum = 0, amplitude = 1, frequency = 1.0 / wavelength, norm = 0;
  for (int octave = 0; octave < octaves; ++octave) {
    // Each octave gets its own seed and a rotation so lattice axes do not line up.
    const double c = 0.8, s = 0.6;
    const double rx = c * x - s * y, ry = s * x + c * y;
    x = rx;
    y = ry;
    sum += amplitude * ValueNoise(seed + octave * 7919, x * frequency, y * frequency);
    norm += amplitude;
    amplitude *= gain;
    frequency *= 2;
  }
  return sum / norm;
}

}  // namespace uwsfm::sim
