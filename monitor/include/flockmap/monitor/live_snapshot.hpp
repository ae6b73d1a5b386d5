#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "flockmap/monitor/monitor_node.hpp"
#include "flockmap/protocol/messages.hpp"
#include "flockmap/protocol/schedule.hpp"
#include "flockmap/scenario/scenario.hpp"

namespace flockmap::monitor {

/// What the live view shows of a run, kept up to date step by step: each agent's last pose and
/// whether it is still in the swarm, the leader, the latest series row and a thinned history
/// of RMSE and coverage. to_json() adds the monitor's current global map and gives the
/// snapshot that /snapshot serves and /events streams (its fields: live_snapshot.cpp).
class LiveSnapshot {
 public:
  /// @pre node outlives the snapshot.
  LiveSnapshot(const MonitorNode& node, const scenario::Scenario& s,
               const protocol::Schedule& schedule);

  /// Every completed step, in step order (O(agents)). An agent absent from `poses` is lost
  /// from that step on.
  void update(const std::vector<protocol::Pose>& poses, const protocol::LeaderState& leader,
              const SeriesRow& row);

  /// @param wall_seconds time since the monitor started, for the rate of the run.
  nlohmann::ordered_json to_json(double wall_seconds) const;

  /// Steps completed so far (0 before the first).
  core::Step steps_done() const { return steps_done_; }
  bool finished() const { return steps_done_ >= steps_; }

 private:
  enum class State { waiting, alive, lost };
  struct Agent {
    State state = State::waiting;
    core::Vec2 q = core::Vec2::Zero();
    bool informed = false;
    core::Step lost_at = -1;
  };
  struct HistoryPoint {
    core::Step step;
    double rmse, coverage, centralized_rmse;
  };

  const MonitorNode& node_;
  std::string name_;
  core::Step steps_;
  double dt_;
  double comm_range_;
  std::vector<double> sensing_range_;
  std::vector<core::Vec2> path_;
  double scale_lo_, scale_hi_;
  double estimate_quantum_;  ///< 10^k: estimates are sent as round(v * q) / q

  core::Step steps_done_ = 0;
  std::vector<Agent> agents_;
  bool have_leader_ = false;
  protocol::LeaderState leader_;
  SeriesRow row_;
  std::vector<HistoryPoint> history_;  ///< every history_stride_-th step
  core::Step history_stride_ = 1;
};

}  // namespace flockmap::monitor
