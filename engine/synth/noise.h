#pragma once
// Procedural noise for viewpoint-independent textures: functions of surface coordinates
// (metres), band-limited by the pixel footprint so that distant surfaces fade to their mean
// instead of aliasing differently in the left and right image.

#include <cstdint>

namespace semap::synth {

/// Value noise in [-1, 1] on the unit integer lattice, C2-smooth (quintic fade).
float ValueNoise(double x, double y, uint32_t seed);

/// Octaves of fractal noise: wavelengths from `max_wavelength_m` halving down to
/// `min_wavelength_m`; each octave's amplitude is `gain` times the previous one.
struct Octaves {
  double max_wavelength_m = 1;
  double min_wavelength_m = 0.01;
  float gain = 0.5f;
};

/// Fractal value noise at surface point (u, v) metres, roughly in [-1, 1]. Octaves whose
/// wavelength is below 4 footprints fade out and vanish below 2 footprints (replaced by their
/// zero mean), so the result is band-limited for a pixel footprint of `footprint_m` metres.
float Fbm(double u, double v, const Octaves& octaves, double footprint_m, uint32_t seed);

/// Box-filtered pulse train: 1 for x in [k period, k period + width), else 0, averaged over
/// [x - footprint/2, x + footprint/2]. Exact, so thin lines (joints, frames) do not alias.
double FilteredPulse(double x, double period, double width, double footprint);

/// Box-filtered step: fraction of [x - footprint/2, x + footprint/2] that lies above `edge`.
double FilteredStep(double x, double edge, double footprint);

/// Uniform in [0, 1) for integer cell (i, j) of a pattern (one slab, one brick, one window).
double CellRandom(int64_t i, int64_t j, uint32_t seed);

}  // namespace semap::synth
