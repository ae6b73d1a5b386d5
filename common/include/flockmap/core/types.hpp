#pragma once

#include <cstdint>

#include <Eigen/Core>

namespace flockmap::core {

using Vec2 = Eigen::Vector2d;

/// Agent identifiers are 0 .. N-1 within a swarm.
using AgentId = std::int32_t;
/// Index of a grid cell, row-major: k = iy * nx + ix.
using CellId = std::int32_t;
/// Discrete time step of the swarm, starting at 0.
using Step = std::int64_t;

}  // namespace flockmap::core
