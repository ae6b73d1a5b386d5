#include "flockmap/plot/simplify.hpp"

#include <utility>

namespace flockmap::plot {

namespace {
// Squared distance from p to the segment a-b.
double distance2_to_segment(const core::Vec2& p, const core::Vec2& a, const core::Vec2& b) {
  const core::Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  if (len2 == 0.0) return (p - a).squaredNorm();
  double t = (p - a).dot(ab) / len2;
  t = t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
  return (p - (a + t * ab)).squaredNorm();
}
}  // namespace

std::vector<std::size_t> simplify_polyline(const std::vector<core::Vec2>& points,
                                           double tolerance) {
  const std::size_t n = points.size();
  if (n <= 2) {
    std::vector<std::size_t> all(n);
    for (std::size_t i = 0; i < n; ++i) all[i] = i;
    return all;
  }
  const double tol2 = tolerance * tolerance;
  std::vector<bool> keep(n, false);
  keep.front() = keep.back() = true;
  std::vector<std::pair<std::size_t, std::size_t>> spans = {{0, n - 1}};
  while (!spans.empty()) {
    const auto [first, last] = spans.back();
    spans.pop_back();
    double worst = -1.0;
    std::size_t worst_at = first;
    for (std::size_t i = first + 1; i < last; ++i) {
      const double d2 = distance2_to_segment(points[i], points[first], points[last]);
      if (d2 > worst) {
        worst = d2;
        worst_at = i;
      }
    }
    if (worst > tol2) {
      keep[worst_at] = true;
      if (worst_at - first > 1) spans.emplace_back(first, worst_at);
      if (last - worst_at > 1) spans.emplace_back(worst_at, last);
    }
  }
  std::vector<std::size_t> kept;
  for (std::size_t i = 0; i < n; ++i) {
    if (keep[i]) kept.push_back(i);
  }
  return kept;
}

}  // namespace flockmap::plot
