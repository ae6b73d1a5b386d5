#pragma once

#include <limits>
#include <map>
#include <memory>
#include <vector>

#include "flockmap/core/fusion.hpp"
#include "flockmap/core/grid.hpp"
#include "flockmap/core/map.hpp"
#include "flockmap/protocol/messages.hpp"

namespace flockmap::monitor {

/// One row of series.csv: the swarm at one step.
struct SeriesRow {
  core::Step step = 0;
  double rmse = std::numeric_limits<double>::quiet_NaN();
  double coverage = 0.0;
  double centralized_rmse = std::numeric_limits<double>::quiet_NaN();
  double tracking_error = std::numeric_limits<double>::quiet_NaN();
  double mean_neighbours = 0.0;
  int components = 0;
  int members = 0;
};

/// What a whole run gives (ALGORITHMS.md section 11).
struct RunSummary {
  core::Step steps = 0;
  double rmse = std::numeric_limits<double>::quiet_NaN();
  double max_abs_error = std::numeric_limits<double>::quiet_NaN();
  double coverage = 0.0;
  double centralized_rmse = std::numeric_limits<double>::quiet_NaN();
  double tracking_error_mean = std::numeric_limits<double>::quiet_NaN();
  double tracking_error_max = std::numeric_limits<double>::quiet_NaN();
  double connected_fraction = std::numeric_limits<double>::quiet_NaN();
  double mean_neighbours = std::numeric_limits<double>::quiet_NaN();
};

/// Everything the monitor needs from one step, already in step order.
struct StepInput {
  core::Step step = 0;
  const std::vector<protocol::Pose>* poses = nullptr;  ///< every member, sorted by id
  const protocol::LeaderState* leader = nullptr;
  std::vector<const protocol::MeasurementReport*> measurements;  ///< this step's, by id
  std::vector<const protocol::EstimateReport*> estimates;        ///< this step's, by id
};

/// Everything a MonitorNode has accumulated, to be kept and restored exactly: a monitor
/// restarted mid-run resumes from it (checkpoint.hpp) and ends with the same map and metrics.
struct MonitorState {
  std::vector<double> centralized_sums, centralized_information;
  std::vector<core::AgentMap> agent_maps;  ///< by agent id
  core::MapErrors errors;
  double centralized_rmse = std::numeric_limits<double>::quiet_NaN();
  core::Step steps = 0, connected_steps = 0, tracking_steps = 0;
  double neighbour_sum = 0.0, tracking_sum = 0.0;
  double tracking_max = std::numeric_limits<double>::quiet_NaN();
  bool tracking_started = false;
};

/// The monitor's logic: the global map by the rule of section 11, the centralised baseline
/// from every measurement, the tracking error, connectivity, and the per-step series.
class MonitorNode {
 public:
  /// @pre truth.size() == grid.size().
  MonitorNode(const core::Grid& grid, std::vector<double> truth, double comm_range);

  SeriesRow on_step(const StepInput& in);

  const core::GlobalMap& global_map() const { return map_; }
  std::vector<double> centralized_estimate() const;
  const std::vector<double>& truth() const { return truth_; }
  const core::Grid& grid() const { return grid_; }
  RunSummary summary() const;

  MonitorState state() const;
  /// Takes up where state() was taken. @pre its vectors are sized for this grid and every
  /// cell id is in range (checkpoint.cpp checks both before).
  void restore(const MonitorState& s);

 private:
  const core::Grid& grid_;
  std::vector<double> truth_;
  double comm_range_;
  core::CentralizedFusion centralized_;
  std::map<core::AgentId, core::AgentMap> agent_maps_;
  core::GlobalMap map_;
  core::MapErrors errors_;
  double centralized_rmse_ = std::numeric_limits<double>::quiet_NaN();

  core::Step steps_ = 0;
  core::Step connected_steps_ = 0;
  double neighbour_sum_ = 0.0;
  bool tracking_started_ = false;
  double tracking_sum_ = 0.0;
  double tracking_max_ = std::numeric_limits<double>::quiet_NaN();
  core::Step tracking_steps_ = 0;
};

}  // namespace flockmap::monitor
