#pragma once

#include <cstdint>
#include <set>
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

/// Samples of one agent that the monitor went on without although the swarm had not agreed
/// that the agent left: steps first..last, `samples` of them (poses, measurements, fused maps).
struct Gap {
  core::AgentId agent = 0;
  core::Step first = 0, last = 0;
  int samples = 0;
};

/// Drives a MonitorNode over a Bus: for each step, waits for every member's pose (and its
/// measurement and fused map when the schedule has them) and the leader's state, then hands
/// the step to the node and to the sinks. Non-blocking, like AgentRunner.
///
/// It waits for a member it suspects too, unless the swarm has agreed that the member leaves
/// (the agents' poses carry it): a map that silently lacked a member's samples would not be
/// the swarm's. If the samples never come (an agent lost in the last steps, before anyone
/// could announce its leave; a monitor restarted after the agents had gone), the process
/// gives up on them (give_up(), after its timeout) and the steps go on without them, each
/// sample skipped so recorded as a gap: results with gaps are incomplete.
class MonitorRunner {
 public:
  /// @pre node, bus and every sink outlive the runner.
  MonitorRunner(MonitorNode& node, protocol::Bus& bus, const protocol::Schedule& schedule,
                std::vector<StepSink*> sinks);

  /// Takes up a run at step `next` with the membership changes adopted before (a restarted
  /// monitor, from its checkpoint). @pre no step was run yet.
  void resume(core::Step next, const std::vector<protocol::ViewChange>& history,
              std::uint64_t late, std::vector<Gap> gaps = {});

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

  /// From now on, while the bus suspects one of `agents`, the steps go on without its
  /// missing samples, each recorded as a gap.
  void give_up(const std::vector<core::AgentId>& agents);
  /// The samples gone without so far, by agent and then step range (contiguous steps merged).
  const std::vector<Gap>& gaps() const { return gaps_; }

 private:
  bool advance();
  bool given_up(core::AgentId a) { return given_up_.count(a) > 0 && bus_.suspected(a); }
  void record_gap(core::AgentId a, core::Step t);

  MonitorNode& node_;
  protocol::Bus& bus_;
  protocol::Schedule schedule_;
  std::vector<StepSink*> sinks_;
  core::Step step_ = 0;
  SeriesRow last_row_;
  std::vector<core::AgentId> waiting_for_;
  protocol::Membership membership_;
  std::uint64_t late_before_ = 0;
  std::set<core::AgentId> given_up_;
  std::vector<Gap> gaps_;
};

}  // namespace flockmap::monitor
