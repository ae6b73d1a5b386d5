#pragma once

#include <vector>

#include "flockmap/core/flocking.hpp"
#include "flockmap/core/types.hpp"

namespace flockmap::core {

/// What the leader needs to plan its sweep (ALGORITHMS.md section 9).
struct SweepSpec {
  double x_min = 0.0, x_max = 0.0, y_min = 0.0, y_max = 0.0;  ///< region to cover
  int agents = 1;                                             ///< n
  double spacing = 1.0;                                       ///< lattice spacing d
  double sensing_range = 1.0;                                 ///< smallest r_s of the flock
  double speed = 0.1;                                         ///< target speed along the path
  Step hold_steps = 0;  ///< steps the target waits at the start while the flock forms
};

/// Estimated width (extent of the agents' positions) of a flock of n agents in an
/// alpha-lattice of spacing d: the diameter of a disc holding n hexagonal cells of area
/// (sqrt 3 / 2) d^2, less one spacing.
double flock_width(int agents, double spacing);

/// Boustrophedon over vertical lanes, bottom to top first. Lanes are evenly spaced so that
/// the spacing is no wider than the flock's sensing footprint (width + 2 r_s).
class SweepPath {
 public:
  explicit SweepPath(const SweepSpec& spec);

  const std::vector<Vec2>& waypoints() const { return waypoints_; }
  double lane_spacing() const { return lane_spacing_; }
  int lanes() const { return static_cast<int>(lane_x_.size()); }
  const std::vector<double>& lane_x() const { return lane_x_; }
  double length() const { return length_; }
  /// First step at which the target stands at the end of the path.
  Step end_step(double dt) const;

  /// Target (position, velocity) at step t with time step dt, and the fraction of the path
  /// covered. Velocity is the path tangent times the speed while moving, 0 otherwise.
  Target target_at(Step t, double dt) const;
  double progress_at(Step t, double dt) const;

 private:
  SweepSpec spec_;
  std::vector<double> lane_x_;
  std::vector<Vec2> waypoints_;
  std::vector<double> cumulative_;  // arc length at each waypoint
  double lane_spacing_ = 0.0;
  double length_ = 0.0;
};

}  // namespace flockmap::core
