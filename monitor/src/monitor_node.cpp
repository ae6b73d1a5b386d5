#include "flockmap/monitor/monitor_node.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "flockmap/core/graph.hpp"

namespace flockmap::monitor {

MonitorNode::MonitorNode(const core::Grid& grid, std::vector<double> truth, double comm_range)
    : grid_(grid),
      truth_(std::move(truth)),
      comm_range_(comm_range),
      centralized_(grid.size()),
      map_(core::assemble_global_map(grid.size(), {})) {
  errors_ = core::map_errors(map_.estimate, truth_);
}

std::vector<double> MonitorNode::centralized_estimate() const {
  std::vector<double> out(static_cast<std::size_t>(grid_.size()));
  for (core::CellId k = 0; k < grid_.size(); ++k) {
    out[static_cast<std::size_t>(k)] = centralized_.estimate(k);
  }
  return out;
}

SeriesRow MonitorNode::on_step(const StepInput& in) {
  SeriesRow row;
  row.step = in.step;
  const auto& poses = *in.poses;
  row.members = static_cast<int>(poses.size());

  for (const auto* m : in.measurements) centralized_.add(m->cells);
  if (!in.estimates.empty()) {
    for (const auto* e : in.estimates) agent_maps_[e->agent] = core::AgentMap{e->agent, e->cells};
    std::vector<core::AgentMap> maps;
    maps.reserve(agent_maps_.size());
    for (const auto& [id, m] : agent_maps_) maps.push_back(m);
    map_ = core::assemble_global_map(grid_.size(), maps);
    errors_ = core::map_errors(map_.estimate, truth_);
    centralized_rmse_ = core::rmse_over(centralized_estimate(), truth_, map_.estimate);
  }
  row.rmse = errors_.rmse;
  row.coverage = errors_.coverage;
  row.centralized_rmse = centralized_rmse_;

  std::vector<core::Vec2> positions;
  positions.reserve(poses.size());
  for (const auto& p : poses) positions.push_back(p.q);
  const auto adjacency = core::neighbour_sets(positions, comm_range_);
  std::size_t degree_sum = 0;
  for (const auto& a : adjacency) degree_sum += a.size();
  row.mean_neighbours =
      poses.empty() ? 0.0 : static_cast<double>(degree_sum) / static_cast<double>(poses.size());
  row.components = core::connected_components(adjacency);

  if (in.leader != nullptr && !in.leader->informed.empty()) {
    core::Vec2 com = core::Vec2::Zero();
    int n = 0;
    for (const auto& p : poses) {
      if (std::binary_search(in.leader->informed.begin(), in.leader->informed.end(), p.agent)) {
        com += p.q;
        ++n;
      }
    }
    if (n > 0) {
      row.tracking_error = (com / n - in.leader->q).norm();
      if (row.tracking_error <= comm_range_) tracking_started_ = true;
      if (tracking_started_) {
        tracking_sum_ += row.tracking_error;
        ++tracking_steps_;
        tracking_max_ = std::isnan(tracking_max_) ? row.tracking_error
                                                  : std::max(tracking_max_, row.tracking_error);
      }
    }
  }

  ++steps_;
  if (row.components == 1) ++connected_steps_;
  neighbour_sum_ += row.mean_neighbours;
  return row;
}

MonitorState MonitorNode::state() const {
  MonitorState s;
  s.centralized_sums = centralized_.weighted_sums();
  s.centralized_information = centralized_.information();
  for (const auto& [id, m] : agent_maps_) s.agent_maps.push_back(m);
  s.errors = errors_;
  s.centralized_rmse = centralized_rmse_;
  s.steps = steps_;
  s.connected_steps = connected_steps_;
  s.tracking_steps = tracking_steps_;
  s.neighbour_sum = neighbour_sum_;
  s.tracking_sum = tracking_sum_;
  s.tracking_max = tracking_max_;
  s.tracking_started = tracking_started_;
  return s;
}

void MonitorNode::restore(const MonitorState& s) {
  centralized_.restore(s.centralized_sums, s.centralized_information);
  agent_maps_.clear();
  for (const auto& m : s.agent_maps) agent_maps_[m.agent] = m;
  std::vector<core::AgentMap> maps;
  maps.reserve(agent_maps_.size());
  for (const auto& [id, m] : agent_maps_) maps.push_back(m);
  map_ = core::assemble_global_map(grid_.size(), maps);  // what on_step made of the same maps
  errors_ = s.errors;
  centralized_rmse_ = s.centralized_rmse;
  steps_ = s.steps;
  connected_steps_ = s.connected_steps;
  tracking_steps_ = s.tracking_steps;
  neighbour_sum_ = s.neighbour_sum;
  tracking_sum_ = s.tracking_sum;
  tracking_max_ = s.tracking_max;
  tracking_started_ = s.tracking_started;
}

RunSummary MonitorNode::summary() const {
  RunSummary s;
  s.steps = steps_;
  s.rmse = errors_.rmse;
  s.max_abs_error = errors_.max_abs_error;
  s.coverage = errors_.coverage;
  s.centralized_rmse = centralized_rmse_;
  if (tracking_steps_ > 0) {
    s.tracking_error_mean = tracking_sum_ / static_cast<double>(tracking_steps_);
    s.tracking_error_max = tracking_max_;
  }
  if (steps_ > 0) {
    s.connected_fraction = static_cast<double>(connected_steps_) / static_cast<double>(steps_);
    s.mean_neighbours = neighbour_sum_ / static_cast<double>(steps_);
  }
  return s;
}

}  // namespace flockmap::monitor
