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

constexpr int kMaxStartDraws = 1000;

// No two agents closer than `min`: robots cannot start on top of each other, and the
// alpha-lattice's repulsion between close agents would scatter the flock.
bool well_separated(const std::vector<core::Vec2>& q, double min) {
  for (std::size_t i = 0; i < q.size(); ++i) {
    for (std::size_t j = i + 1; j < q.size(); ++j) {
      if ((q[i] - q[j]).norm() < min) return false;
    }
  }
  return true;
}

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

  const auto n = static_cast<std::size_t>(std::max(agents.count, 0));
  core::Rng rng(core::derive_seed(seed, core::kStartPositionStream));
  std::vector<core::Vec2> positions(n);
  const double min_separation = 0.5 * flocking.d;
  for (int draw = 0; draw < kMaxStartDraws; ++draw) {
    for (auto& q : positions) {
      const double x = rng.uniform(agents.start_x_min, agents.start_x_max);
      const double y = rng.uniform(agents.start_y_min, agents.start_y_max);
      q = core::Vec2(x, y);
    }
    if (well_separated(positions, min_separation) &&
        (n <= 1 ||
         core::connected_components(core::neighbour_sets(positions, agents.comm_range)) == 1)) {
      return positions;
    }
  }
  throw ScenarioError(
      source, "agents.start_region",
      fmt::format("no start found in {} draws in which the {} agents are connected (comm_range "
                  "{}) and at least d / 2 = {} apart, in a {} x {} region; make the region "
                  "smaller (or larger, if it is too crowded)",
                  kMaxStartDraws, agents.count, agents.comm_range, min_separation,
                  agents.start_x_max - agents.start_x_min,
                  agents.start_y_max - agents.start_y_min));
}

double Scenario::min_sensing_range() const {
  if (agents.sensing_range.empty()) return 0.0;
  return *std::min_element(agents.sensing_range.begin(), agents.sensing_range.end());
}

}  // namespace flockmap::scenario
