#pragma once
// Portable deterministic randomness for the synthetic world. std::mt19937_64's output sequence
// is fixed by the standard, but std::*_distribution is not, so the distributions are our own.
// Per-pixel and per-texel randomness comes from integer hashes (no state, no thread order).

#include <cstdint>
#include <random>
#include <vector>

#include "core/error.h"

namespace semap::synth {

/// SplitMix64 finaliser: a bijective 64-bit mix.
constexpr uint64_t Mix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// Hash of an ordered pair of keys.
constexpr uint64_t HashCombine(uint64_t a, uint64_t b) { return Mix64(a ^ Mix64(b)); }

/// Cheap 32-bit integer hash (Wellons' lowbias32), for per-texel lattice values.
constexpr uint32_t Hash32(uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352du;
  x ^= x >> 15;
  x *= 0x846ca68bu;
  x ^= x >> 16;
  return x;
}

/// Hash of a 2D integer lattice point and a seed.
constexpr uint32_t HashCell(int32_t i, int32_t j, uint32_t seed) {
  return Hash32(static_cast<uint32_t>(i) * 0x8da6b343u ^ Hash32(static_cast<uint32_t>(j) ^ seed));
}

/// Uniform in [0, 1) from 32 hash bits.
constexpr double UnitFrom32(uint32_t bits) { return bits * 0x1.0p-32; }
/// Uniform in [0, 1) from the high 53 of 64 bits.
constexpr double UnitFrom64(uint64_t bits) { return static_cast<double>(bits >> 11) * 0x1.0p-53; }

/// Approximately standard normal (Irwin-Hall sum of four uniforms, unit variance) from a key.
inline double HashGaussian(uint64_t key) {
  const uint64_t h = Mix64(key);
  const double sum = static_cast<double>(h & 0xFFFF) + static_cast<double>((h >> 16) & 0xFFFF) +
                     static_cast<double>((h >> 32) & 0xFFFF) + static_cast<double>(h >> 48);
  // Each 16-bit value has mean 32767.5 and variance ~65536^2 / 12; the sum's sd is 65536/sqrt(3).
  return (sum - 4 * 32767.5) * (1.7320508075688772 / 65536.0);
}

/// A seeded generator with explicit, portable distributions. Not thread-safe; give each
/// thread or each independent stream its own Rng (see Fork).
class Rng {
 public:
  explicit Rng(uint64_t seed) : engine_(Mix64(seed)) {}

  /// An independent generator for sub-stream `stream`; advances this generator once.
  Rng Fork(uint64_t stream) { return Rng(HashCombine(engine_(), stream)); }

  uint64_t Bits() { return engine_(); }
  /// Uniform in [0, 1).
  double Uniform() { return UnitFrom64(engine_()); }
  /// Uniform in [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  /// Uniform integer in [lo, hi] (inclusive).
  int UniformInt(int lo, int hi) {
    SEMAP_CHECK(hi >= lo);
    const uint64_t span = static_cast<uint64_t>(hi - lo) + 1;
    return lo + static_cast<int>(engine_() % span);
  }
  bool Bernoulli(double p) { return Uniform() < p; }
  /// Standard normal by Box-Muller.
  double Normal();
  template <typename T>
  const T& Pick(const std::vector<T>& items) {
    SEMAP_CHECK(!items.empty());
    return items[UniformInt(0, static_cast<int>(items.size()) - 1)];
  }

 private:
  std::mt19937_64 engine_;
};

}  // namespace semap::synth
