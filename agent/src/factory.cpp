#include "flockmap/agent/factory.hpp"

#include <utility>

#include "flockmap/core/random.hpp"

namespace flockmap::agent {

AgentConfig agent_config(const scenario::Scenario& s, core::AgentId id) {
  AgentConfig c;
  c.id = id;
  c.cells = s.make_grid().size();
  // Ids beyond agents.count (agents that join a running swarm) take the sensing range of id
  // modulo count.
  const auto n = s.agents.sensing_range.size();
  c.sensing_range = s.agents.sensing_range.at(static_cast<std::size_t>(id) % n);
  c.comm_range = s.agents.comm_range;
  c.consensus = s.consensus;
  c.temporal = s.temporal;
  c.flocking = s.flocking;
  c.dt = s.dt;
  c.max_speed = s.agents.max_speed;
  return c;
}

std::unique_ptr<AgentNode> make_simulated_agent(const scenario::Scenario& s, core::AgentId id,
                                                const core::Vec2& start, const core::Grid& grid,
                                                std::shared_ptr<const std::vector<double>> truth) {
  AgentConfig config = agent_config(s, id);
  auto sensor = std::make_unique<SimulatedSensor>(
      grid, std::move(truth), config.sensing_range, s.consensus.c_v,
      core::derive_seed(s.seed, static_cast<std::uint64_t>(id)));
  return std::make_unique<AgentNode>(config, core::Kinematics{start, core::Vec2::Zero()},
                                     std::move(sensor));
}

core::Vec2 start_position(const scenario::Scenario& s, core::AgentId id) {
  const auto starts = s.start_positions();
  return starts.at(static_cast<std::size_t>(id) % starts.size());
}

}  // namespace flockmap::agent
