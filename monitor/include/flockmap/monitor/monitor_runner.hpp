#pragma once

#include <cstdint>
#include <utility>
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

  /// Takes up a run at step `next` with the membership changes adopted before (a restarted
  /// monitor, from its checkpoint). @pre no step was run yet.
  void resume(core::Step next, const std::vector<protocol::ViewChange>& history,
              std::uint64_t late);

  /// Replaces the sinks (one may need the runner itself, as a checkpoint does).
  void set_sinks(std::vector<StepSink*> sinks) { sinks_ = std::move(sinks); }

  bool poll();
  bool finished() const { return step_ >= schedule_.steps; }
  core::Step step() const { return step_; }
  const SeriesRow& last_row() const { return last_row_; }
  const protocol::Membership& membership() const { return membership_; }
  /// Changes learned late, by this runner and the ones it resumed from.
  std::uint64_t late() const { return late_before_ + membership_.late(); }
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
  std::uint64_t late_before_ = 0;
};

}  // namespace flockmap::monitor
