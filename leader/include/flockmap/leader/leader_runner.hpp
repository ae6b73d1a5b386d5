#pragma once

#include <functional>
#include <vector>

#include "flockmap/core/path.hpp"
#include "flockmap/protocol/bus.hpp"
#include "flockmap/protocol/schedule.hpp"

namespace flockmap::leader {

/// The virtual leader (ALGORITHMS.md section 9): moves the target along the sweep, chooses
/// the informed agents (the k closest to the target at a selection step, or when an informed
/// agent is lost) and sends the target to those agents only. Non-blocking, like AgentRunner.
class LeaderRunner {
 public:
  /// @pre bus outlives the runner.
  LeaderRunner(protocol::Bus& bus, core::SweepPath path, const protocol::Schedule& schedule,
               double dt);

  /// May the leader start step t? (Default: always.) A process paces the swarm to its
  /// monitor with this: informed agents wait for the leader's command every step, and the
  /// others wait for them, so the whole swarm keeps within a window of the monitor.
  void set_gate(std::function<bool(core::Step)> may_start) { gate_ = std::move(may_start); }
  /// Whether the last poll() stopped at the gate.
  bool gated() const { return gated_; }

  bool poll();
  bool finished() const { return step_ >= schedule_.steps; }
  core::Step step() const { return step_; }
  const std::vector<core::AgentId>& informed() const { return informed_; }
  const core::SweepPath& path() const { return path_; }
  /// Agents whose pose the last poll() was waiting for.
  const std::vector<core::AgentId>& waiting_for() const { return waiting_for_; }
  /// Informed agents chosen after a loss, over the whole run.
  int replacements() const { return replacements_; }

 private:
  bool advance();

  protocol::Bus& bus_;
  core::SweepPath path_;
  protocol::Schedule schedule_;
  double dt_;
  core::Step step_ = 0;
  std::vector<core::AgentId> informed_;
  int replacements_ = 0;
  std::vector<core::AgentId> waiting_for_;
  std::vector<core::AgentId> sent_ahead_;  ///< sorted: got the next step's command already
  std::function<bool(core::Step)> gate_;
  bool gated_ = false;
};

}  // namespace flockmap::leader
