#include "flockmap/core/measurement.hpp"

#include <cmath>

namespace flockmap::core {

std::vector<Measurement> measure(const Grid& grid, const std::vector<double>& truth, const Vec2& q,
                                 double r_s, double c_v, Rng& rng) {
  std::vector<CellId> cells;
  grid.cells_within(q, r_s, cells);
  std::vector<Measurement> out;
  out.reserve(cells.size());
  for (CellId k : cells) {
    const double v = measurement_variance((grid.centre(k) - q).squaredNorm(), c_v, r_s);
    out.push_back({k, truth[static_cast<std::size_t>(k)] + std::sqrt(v) * rng.normal(), v});
  }
  return out;
}

}  // namespace flockmap::core
