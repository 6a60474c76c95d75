// SPDX-License-Identifier: MIT
#pragma once
/// @file The ensemble's random numbers: SplitMix64 (Steele, Lea & Flood, "Fast splittable
/// pseudorandom number generators", OOPSLA 2014) and floe's own transforms to a uniform and a
/// normal draw, so that one seed gives the same members everywhere (std::uniform_real_distribution
/// and std::normal_distribution are not specified to the bit and differ between libraries).
#include <cmath>
#include <cstdint>

namespace engine {

class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, 1): the top 53 bits, every value a multiple of 2^-53.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  /// Standard normal by Box–Muller (one of the pair: each draw takes two uniforms, so a member's
  /// stream does not depend on how many normals came before).
  double normal() {
    const double u1 = 1.0 - uniform();  // (0, 1]: the logarithm stays finite
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }

 private:
  std::uint64_t state_;
};

/// The generator of member `member` of the ensemble seeded with `seed`: its own stream, the same
/// whatever the ensemble's size.
inline SplitMix64 member_stream(std::uint64_t seed, std::uint64_t member) {
  SplitMix64 mix(seed);
  const std::uint64_t a = mix.next();
  SplitMix64 mix_member(a ^ (member * 0xD1B54A32D192ED03ull + 1));
  return SplitMix64(mix_member.next());
}

}  // namespace engine
