#include "flockmap/agent/sensor.hpp"

#include <utility>

namespace flockmap::agent {

SimulatedSensor::SimulatedSensor(const core::Grid& grid,
                                 std::shared_ptr<const std::vector<double>> truth,
                                 double sensing_range, double c_v, std::uint64_t seed)
    : grid_(grid), truth_(std::move(truth)), sensing_range_(sensing_range), c_v_(c_v), rng_(seed) {}

std::vector<core::Measurement> SimulatedSensor::sense(const core::Vec2& q, core::Step /*t*/) {
  return core::measure(grid_, *truth_, q, sensing_range_, c_v_, rng_);
}

}  // namespace flockmap::agent
