#pragma once

#include <cstdint>

namespace flockmap::core {

/// splitmix64 finaliser: a bijective mix used to derive independent seeds.
std::uint64_t mix_seed(std::uint64_t x);

/// Seed of one named stream of one master seed, e.g. derive_seed(seed, agent_id).
std::uint64_t derive_seed(std::uint64_t master, std::uint64_t stream);

/// xoshiro256** with a portable uniform and normal distribution, so a seed gives the same
/// numbers with every compiler and standard library (std::normal_distribution does not).
class Rng {
 public:
  explicit Rng(std::uint64_t seed);
  std::uint64_t next_u64();
  /// Uniform on [0, 1), 53 random bits.
  double uniform();
  /// Uniform on [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Standard normal (Marsaglia polar method).
  double normal();

 private:
  std::uint64_t s_[4];
  bool has_spare_ = false;
  double spare_ = 0.0;
};

/// Stream ids for derive_seed: agents use their id; other consumers use these.
inline constexpr std::uint64_t kStartPositionStream = 0x5354415254ULL;  // "START"

}  // namespace flockmap::core
