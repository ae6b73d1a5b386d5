#pragma once

#include <vector>

#include "flockmap/core/grid.hpp"
#include "flockmap/core/random.hpp"
#include "flockmap/core/types.hpp"

namespace flockmap::core {

/// One observed cell: m = F^k + n, n ~ N(0, variance) (3).
struct Measurement {
  CellId cell = 0;
  double value = 0.0;
  double variance = 0.0;
};

/// V = (dist^2 + c_v) / r_s^2 (5).
inline double measurement_variance(double dist2, double c_v, double r_s) {
  return (dist2 + c_v) / (r_s * r_s);
}

/// Measures every cell within r_s of q (observability (4)) in increasing cell id, drawing one
/// normal deviate per cell from rng in that order. truth[k] is F at cell k.
std::vector<Measurement> measure(const Grid& grid, const std::vector<double>& truth, const Vec2& q,
                                 double r_s, double c_v, Rng& rng);

}  // namespace flockmap::core
