#include "flockmap/core/map.hpp"

#include <cmath>

namespace flockmap::core {

GlobalMap assemble_global_map(int cells, const std::vector<AgentMap>& maps) {
  const auto n = static_cast<std::size_t>(cells);
  GlobalMap g{std::vector<double>(n, std::numeric_limits<double>::quiet_NaN()),
              std::vector<double>(n, 0.0), std::vector<AgentId>(n, -1)};
  for (const auto& m : maps) {
    for (const auto& c : m.cells) {
      const auto k = static_cast<std::size_t>(c.cell);
      const bool better = g.source[k] < 0 || c.confidence > g.confidence[k] ||
                          (c.confidence == g.confidence[k] && m.agent < g.source[k]);
      if (better && c.confidence > 0.0) {
        g.estimate[k] = c.estimate;
        g.confidence[k] = c.confidence;
        g.source[k] = m.agent;
      }
    }
  }
  return g;
}

MapErrors map_errors(const std::vector<double>& estimate, const std::vector<double>& truth) {
  MapErrors e;
  double sq = 0.0, worst = 0.0;
  for (std::size_t k = 0; k < estimate.size(); ++k) {
    if (std::isnan(estimate[k])) continue;
    const double err = estimate[k] - truth[k];
    sq += err * err;
    worst = std::max(worst, std::abs(err));
    ++e.known;
  }
  if (!estimate.empty())
    e.coverage = static_cast<double>(e.known) / static_cast<double>(estimate.size());
  if (e.known > 0) {
    e.rmse = std::sqrt(sq / e.known);
    e.max_abs_error = worst;
  }
  return e;
}

double rmse_over(const std::vector<double>& other, const std::vector<double>& truth,
                 const std::vector<double>& mask) {
  double sq = 0.0;
  int n = 0;
  for (std::size_t k = 0; k < mask.size(); ++k) {
    if (std::isnan(mask[k])) continue;
    if (std::isnan(other[k])) return std::numeric_limits<double>::quiet_NaN();
    const double err = other[k] - truth[k];
    sq += err * err;
    ++n;
  }
  return n > 0 ? std::sqrt(sq / n) : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace flockmap::core
