#pragma once

#include <limits>
#include <vector>

#include "flockmap/core/fusion.hpp"
#include "flockmap/core/types.hpp"

namespace flockmap::core {

/// The global map by the monitor's rule (ALGORITHMS.md section 11): for each cell, the
/// estimate of the agent with the largest fused confidence (ties: the lowest agent id).
struct GlobalMap {
  std::vector<double> estimate;    ///< NaN where unknown
  std::vector<double> confidence;  ///< 0 where unknown
  std::vector<AgentId> source;     ///< agent whose estimate was taken; -1 where unknown
};

/// One agent's fused map as the monitor holds it: estimate and confidence per known cell.
struct AgentMap {
  AgentId agent = 0;
  std::vector<CellEstimate> cells;  ///< sorted by cell id
};

/// @pre every cell id of every map within [0, cells).
GlobalMap assemble_global_map(int cells, const std::vector<AgentMap>& maps);

/// Error statistics of an estimate against the truth over the cells where it is known.
struct MapErrors {
  double rmse = std::numeric_limits<double>::quiet_NaN();
  double max_abs_error = std::numeric_limits<double>::quiet_NaN();
  double coverage = 0.0;  ///< fraction of cells with an estimate
  int known = 0;
};

MapErrors map_errors(const std::vector<double>& estimate, const std::vector<double>& truth);

/// RMSE of `other` over the cells where `mask` is known (not NaN); NaN if there are none or
/// `other` is unknown at one of them.
double rmse_over(const std::vector<double>& other, const std::vector<double>& truth,
                 const std::vector<double>& mask);

}  // namespace flockmap::core
