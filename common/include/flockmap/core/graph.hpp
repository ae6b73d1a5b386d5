#pragma once

#include <vector>

#include "flockmap/core/types.hpp"

namespace flockmap::core {

/// Neighbour sets (6) for agents at `positions` (index = agent slot), range r: j != i with
/// ||q_j - q_i|| <= r, each list in increasing slot order. Symmetric by construction.
std::vector<std::vector<int>> neighbour_sets(const std::vector<Vec2>& positions, double r);

/// Slots j != i within r of positions[i], increasing.
std::vector<int> neighbours_of(int i, const std::vector<Vec2>& positions, double r);

/// Number of connected components of the graph given by neighbour lists.
int connected_components(const std::vector<std::vector<int>>& adjacency);

/// The k agents closest to `target` (ties: the lower id), as ids in increasing order.
/// `ids[i]` is the id of the agent at positions[i].
std::vector<AgentId> select_informed(const std::vector<AgentId>& ids,
                                     const std::vector<Vec2>& positions, const Vec2& target, int k);

}  // namespace flockmap::core
