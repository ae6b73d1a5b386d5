#pragma once

#include <memory>
#include <vector>

#include "flockmap/agent/agent_node.hpp"
#include "flockmap/scenario/scenario.hpp"

namespace flockmap::agent {

/// Agent `id`'s configuration from the scenario.
AgentConfig agent_config(const scenario::Scenario& s, core::AgentId id);

/// Where agent `id` starts: its scenario start position; an id beyond agents.count (a
/// joining agent) starts where agent id % count started.
core::Vec2 start_position(const scenario::Scenario& s, core::AgentId id);

/// Agent `id` with a simulated sensor over `truth`, starting at its scenario start position
/// at rest. @pre grid outlives the node; truth->size() == grid.size().
std::unique_ptr<AgentNode> make_simulated_agent(const scenario::Scenario& s, core::AgentId id,
                                                const core::Vec2& start, const core::Grid& grid,
                                                std::shared_ptr<const std::vector<double>> truth);

}  // namespace flockmap::agent
