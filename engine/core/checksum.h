#pragma once
// FNV-1a, 64 bit: a stable hash of bytes (std::hash is not stable across runs or platforms),
// used for cache keys and for the checksums that model files end with.

#include <cstdint>
#include <string_view>

namespace semap {

inline constexpr std::uint64_t kFnv1aSeed = 1469598103934665603ULL;

/// The hash of `bytes`, continuing from `hash` (the seed, or the hash of earlier bytes).
constexpr std::uint64_t Fnv1a(std::string_view bytes, std::uint64_t hash = kFnv1aSeed) {
  for (const char c : bytes) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 1099511628211ULL;
  }
  return hash;
}

}  // namespace semap
