#include "flockmap/core/path.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace flockmap::core {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

double flock_width(int agents, double spacing) {
  // A disc of n hexagonal cells has diameter 2 R; the agents sit at cell centres, half a
  // spacing inside its rim (n = 7: 1.78 d against the hexagon's 2 d; n = 1: 0).
  const double diameter = 2.0 * spacing * std::sqrt(agents * std::sqrt(3.0) / (2.0 * kPi));
  return std::max(0.0, diameter - spacing);
}

SweepPath::SweepPath(const SweepSpec& spec) : spec_(spec) {
  if (!(spec.x_max > spec.x_min) || !(spec.y_max > spec.y_min) || spec.agents < 1 ||
      !(spec.spacing > 0.0) || !(spec.sensing_range > 0.0) || !(spec.speed > 0.0) ||
      spec.hold_steps < 0) {
    throw std::invalid_argument("sweep: invalid region, flock or speed");
  }
  const double footprint = flock_width(spec.agents, spec.spacing) + 2.0 * spec.sensing_range;
  const double width = spec.x_max - spec.x_min;
  const int lanes = std::max(1, static_cast<int>(std::ceil(width / footprint - 1e-9)));
  lane_spacing_ = width / lanes;
  for (int i = 0; i < lanes; ++i) {
    const double x = spec.x_min + (i + 0.5) * lane_spacing_;
    lane_x_.push_back(x);
    const bool up = i % 2 == 0;
    waypoints_.emplace_back(x, up ? spec.y_min : spec.y_max);
    waypoints_.emplace_back(x, up ? spec.y_max : spec.y_min);
  }
  cumulative_.push_back(0.0);
  for (std::size_t i = 1; i < waypoints_.size(); ++i) {
    cumulative_.push_back(cumulative_.back() + (waypoints_[i] - waypoints_[i - 1]).norm());
  }
  length_ = cumulative_.back();
}

Step SweepPath::end_step(double dt) const {
  return spec_.hold_steps + static_cast<Step>(std::ceil(length_ / (spec_.speed * dt) - 1e-9));
}

double SweepPath::progress_at(Step t, double dt) const {
  if (t <= spec_.hold_steps) return 0.0;
  const double s = static_cast<double>(t - spec_.hold_steps) * dt * spec_.speed;
  return std::min(1.0, s / length_);
}

Target SweepPath::target_at(Step t, double dt) const {
  Target out;
  const double s = progress_at(t, dt) * length_;
  if (t < spec_.hold_steps || s >= length_) {
    out.q = t < spec_.hold_steps ? waypoints_.front() : waypoints_.back();
    return out;
  }
  // The segment [i, i+1] that holds arc length s (the one ahead at a waypoint).
  std::size_t i = static_cast<std::size_t>(
      std::upper_bound(cumulative_.begin(), cumulative_.end(), s) - cumulative_.begin());
  i = std::min(std::max<std::size_t>(i, 1), waypoints_.size() - 1) - 1;
  const Vec2 a = waypoints_[i], b = waypoints_[i + 1];
  const double seg = cumulative_[i + 1] - cumulative_[i];
  const Vec2 tangent = (b - a) / seg;
  out.q = a + tangent * (s - cumulative_[i]);
  out.p = tangent * spec_.speed;
  return out;
}

}  // namespace flockmap::core
