#pragma once

#include <memory>
#include <vector>

#include "flockmap/core/grid.hpp"
#include "flockmap/core/measurement.hpp"
#include "flockmap/core/random.hpp"

namespace flockmap::agent {

/// Where an agent's readings come from: a simulation of (3)-(5) here, hardware on a robot.
class Sensor {
 public:
  virtual ~Sensor() = default;
  /// Readings of every cell the sensor observes from q at step t, in increasing cell id.
  virtual std::vector<core::Measurement> sense(const core::Vec2& q, core::Step t) = 0;
};

/// The measurement model of ALGORITHMS.md section 2 over a known truth, with the agent's own
/// random stream (derive_seed(seed, id)).
class SimulatedSensor final : public Sensor {
 public:
  /// @pre truth->size() == grid.size(); grid and truth outlive the sensor.
  SimulatedSensor(const core::Grid& grid, std::shared_ptr<const std::vector<double>> truth,
                  double sensing_range, double c_v, std::uint64_t seed);
  std::vector<core::Measurement> sense(const core::Vec2& q, core::Step t) override;

 private:
  const core::Grid& grid_;
  std::shared_ptr<const std::vector<double>> truth_;
  double sensing_range_;
  double c_v_;
  core::Rng rng_;
};

}  // namespace flockmap::agent
