#include "flockmap/scenario/scenario.hpp"

#include <algorithm>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>

#include "flockmap/core/graph.hpp"
#include "flockmap/core/random.hpp"

namespace flockmap::scenario {

namespace {

std::string compose_message(const std::string& source, const std::string& key,
                            const std::string& reason) {
  if (key.empty()) return source + ": " + reason;
  return source + ": " + key + ": " + reason;
}

constexpr int kMaxStartDraws = 100;
constexpr int kMaxPlacementAttempts = 1000;

}  // namespace

ScenarioError::ScenarioError(const std::string& source, const std::string& key,
                             const std::string& reason)
    : std::runtime_error(compose_message(source, key, reason)),
      source_(source),
      key_(key),
      reason_(reason) {}

core::Grid Scenario::make_grid() const {
  try {
    return core::Grid(grid.x_min, grid.x_max, grid.y_min, grid.y_max, grid.spacing);
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(source, "grid", e.what());
  }
}

std::unique_ptr<core::Field> Scenario::make_field() const {
  if (!field.file.empty()) {
    try {
      return core::read_lattice_field_csv(field.file);
    } catch (const std::exception& e) {
      throw ScenarioError(source, "field.file", e.what());
    }
  }
  try {
    return std::make_unique<core::GaussianMixtureField>(field.gaussians);
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(source, "field.gaussians", e.what());
  }
}

core::SweepPath Scenario::make_path() const {
  const core::Grid g = make_grid();
  core::SweepSpec spec;
  spec.x_min = g.x_min();
  spec.x_max = g.x_max();
  spec.y_min = g.y_min();
  spec.y_max = g.y_max();
  spec.agents = agents.count;
  spec.spacing = flocking.d;
  spec.sensing_range = min_sensing_range();
  spec.speed = leader.speed;
  spec.hold_steps = leader.hold_steps;
  return core::SweepPath(spec);
}

core::Step Scenario::total_steps() const {
  if (steps) return *steps;
  return make_path().end_step(dt);
}

std::vector<core::Vec2> Scenario::start_positions() const {
  if (!agents.positions.empty()) return agents.positions;

  // Random sequential placement: each agent uniformly in the region, re-drawn until it is at
  // least d / 2 from every agent placed before it and within comm_range of one of them, so
  // the start is connected and nobody starts on top of anybody. A whole draw that gets stuck
  // starts over.
  const auto n = static_cast<std::size_t>(std::max(agents.count, 0));
  core::Rng rng(core::derive_seed(seed, core::kStartPositionStream));
  const double min_separation = 0.5 * flocking.d;
  const double r2 = agents.comm_range * agents.comm_range;
  std::vector<core::Vec2> positions;
  positions.reserve(n);
  for (int draw = 0; draw < kMaxStartDraws; ++draw) {
    positions.clear();
    while (positions.size() < n) {
      bool placed = false;
      for (int attempt = 0; attempt < kMaxPlacementAttempts && !placed; ++attempt) {
        const double x = rng.uniform(agents.start_x_min, agents.start_x_max);
        const double y = rng.uniform(agents.start_y_min, agents.start_y_max);
        const core::Vec2 q(x, y);
        bool linked = positions.empty();
        bool clear = true;
        for (const auto& other : positions) {
          const double d2 = (other - q).squaredNorm();
          clear = clear && d2 >= min_separation * min_separation;
          linked = linked || d2 <= r2;
        }
        if (clear && linked) {
          positions.push_back(q);
          placed = true;
        }
      }
      if (!placed) break;
    }
    if (positions.size() == n) return positions;
  }
  throw ScenarioError(
      source, "agents.start_region",
      fmt::format("could not place {} agents in the {} x {} region, each at least d / 2 = {} "
                  "from the others and within comm_range {} of one of them ({} attempts); "
                  "make the region larger if it is crowded, smaller if it is sparse",
                  agents.count, agents.start_x_max - agents.start_x_min,
                  agents.start_y_max - agents.start_y_min, min_separation, agents.comm_range,
                  kMaxStartDraws * kMaxPlacementAttempts));
}

double Scenario::min_sensing_range() const {
  if (agents.sensing_range.empty()) return 0.0;
  return *std::min_element(agents.sensing_range.begin(), agents.sensing_range.end());
}

}  // namespace flockmap::scenario
