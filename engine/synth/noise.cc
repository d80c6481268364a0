#include "synth/noise.h"

#include <algorithm>
#include <cmath>

#include "synth/random.h"

namespace semap::synth {
namespace {

inline double Fade(double t) { return t * t * t * (t * (t * 6 - 15) + 10); }

inline float LatticeValue(int32_t i, int32_t j, uint32_t seed) {
  return static_cast<float>(HashCell(i, j, seed)) * (2.0f / 4294967296.0f) - 1.0f;
}

/// Integral of the pulse train from 0 to x.
inline double PulseIntegral(double x, double period, double width) {
  const double k = std::floor(x / period);
  return k * width + std::min(x - k * period, width);
}

}  // namespace

float ValueNoise(double x, double y, uint32_t seed) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto i = static_cast<int32_t>(static_cast<int64_t>(fx));
  const auto j = static_cast<int32_t>(static_cast<int64_t>(fy));
  const float tx = static_cast<float>(Fade(x - fx)), ty = static_cast<float>(Fade(y - fy));
  const float v00 = LatticeValue(i, j, seed), v10 = LatticeValue(i + 1, j, seed);
  const float v01 = LatticeValue(i, j + 1, seed), v11 = LatticeValue(i + 1, j + 1, seed);
  const float a = v00 + (v10 - v00) * tx, b = v01 + (v11 - v01) * tx;
  return a + (b - a) * ty;
}

float Fbm(double u, double v, const Octaves& octaves, double footprint_m, uint32_t seed) {
  float sum = 0, total = 0, amplitude = 1;
  uint32_t octave_seed = seed;
  for (double wavelength = octaves.max_wavelength_m; wavelength >= octaves.min_wavelength_m * 0.999;
       wavelength *= 0.5) {
    total += amplitude;
    const double ratio = wavelength / std::max(footprint_m, 1e-9);
    const float weight = static_cast<float>(std::clamp((ratio - 2.0) * 0.5, 0.0, 1.0));
    if (weight > 0) {
      const double f = 1.0 / wavelength;
      // Offsets decorrelate the lattices of successive octaves.
      sum += amplitude * weight * ValueNoise(u * f + 0.37, v * f + 0.71, octave_seed);
    }
    amplitude *= octaves.gain;
    octave_seed = Hash32(octave_seed + 0x9e3779b9u);
  }
  return total > 0 ? sum / total * 1.6f : 0.0f;
}

double FilteredPulse(double x, double period, double width, double footprint) {
  if (footprint < 1e-6 * period) {
    const double r = x - std::floor(x / period) * period;
    return r < width ? 1.0 : 0.0;
  }
  const double h = 0.5 * footprint;
  return (PulseIntegral(x + h, period, width) - PulseIntegral(x - h, period, width)) / footprint;
}

double FilteredStep(double x, double edge, double footprint) {
  const double h = 0.5 * std::max(footprint, 1e-9);
  return std::clamp((x - edge + h) / (2 * h), 0.0, 1.0);
}

double CellRandom(int64_t i, int64_t j, uint32_t seed) {
  return UnitFrom32(HashCell(static_cast<int32_t>(i), static_cast<int32_t>(j), seed));
}

}  // namespace semap::synth
