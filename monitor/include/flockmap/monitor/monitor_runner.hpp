#pragma once

#include <vector>

#include "flockmap/monitor/monitor_node.hpp"
#include "flockmap/protocol/bus.hpp"
#include "flockmap/protocol/membership.hpp"
#include "flockmap/protocol/schedule.hpp"

namespace flockmap::monitor {

/// Receives each completed step from the monitor, in step order.
class StepSink {
 public:
  virtual ~StepSink() = default;
  virtual void on_step(const std::vector<protocol::Pose>& poses,
                       const protocol::LeaderState& leader, const SeriesRow& row) = 0;
};

/// Drives a MonitorNode over a Bus: for each step, waits for every member's pose (and its
/// measurement and fused map when the schedule has them) and the leader's state, then hands
/// the step to the node and to the sinks. Non-blocking, like AgentRunner.
class MonitorRunner {
 public:
  /// @pre node, bus and every sink outlive the runner.
  MonitorRunner(MonitorNode& node, protocol::Bus& bus, const protocol::Schedule& schedule,
                std::vector<StepSink*> sinks);

  bool poll();
  bool finished() const { return step_ >= schedule_.steps; }
  core::Step step() const { return step_; }
  const SeriesRow& last_row() const { return last_row_; }
  const protocol::Membership& membership() const { return membership_; }
  /// Agents whose samples the last poll() was waiting for (empty: the leader's state).
  const std::vector<core::AgentId>& waiting_for() const { return waiting_for_; }

 private:
  bool advance();

  MonitorNode& node_;
  protocol::Bus& bus_;
  protocol::Schedule schedule_;
  std::vector<StepSink*> sinks_;
  core::Step step_ = 0;
  SeriesRow last_row_;
  std::vector<core::AgentId> waiting_for_;
  protocol::Membership membership_;
};

}  // namespace flockmap::monitor
