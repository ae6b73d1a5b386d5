#pragma once

#include <functional>
#include <vector>

#include "flockmap/core/path.hpp"
#include "flockmap/protocol/bus.hpp"
#include "flockmap/protocol/membership.hpp"
#include "flockmap/protocol/schedule.hpp"

namespace flockmap::leader {

/// The virtual leader (ALGORITHMS.md section 9): moves the target along the sweep, chooses
/// the informed agents (the k closest to the target at a selection step, or when an informed
/// agent is lost) and sends the target to those agents only. Non-blocking, like AgentRunner.
class LeaderRunner {
 public:
  /// @pre bus outlives the runner. `lookahead`: at step t the commands of steps up to
  /// t + lookahead go out (the path does not depend on the agents), so that informed agents
  /// do not wait for a leader that sees their poses late.
  LeaderRunner(protocol::Bus& bus, core::SweepPath path, const protocol::Schedule& schedule,
               double dt, int lookahead = 1);

  /// May the leader start step t? (Default: always.) A process paces the swarm to its
  /// monitor with this: informed agents wait for the leader's command every step, and the
  /// others wait for them, so the whole swarm keeps within a window of the monitor.
  void set_gate(std::function<bool(core::Step)> may_start) { gate_ = std::move(may_start); }
  /// Whether the last poll() stopped at the gate.
  bool gated() const { return gated_; }

  /// A restarted leader takes over at step `step` with the informed set the agents report
  /// (their poses' informed flags): the target is a function of the step alone, so it goes
  /// on sending exactly what the lost one would have. @pre before the first poll().
  void resume(core::Step step, std::vector<core::AgentId> informed);

  bool poll();
  bool finished() const { return step_ >= schedule_.steps; }
  core::Step step() const { return step_; }
  const std::vector<core::AgentId>& informed() const { return informed_; }
  const core::SweepPath& path() const { return path_; }
  /// Agents whose pose the last poll() was waiting for.
  const std::vector<core::AgentId>& waiting_for() const { return waiting_for_; }
  const protocol::Membership& membership() const { return membership_; }
  /// Informed agents chosen after a loss, over the whole run.
  int replacements() const { return replacements_; }

 private:
  bool advance();
  void send(core::AgentId a, core::Step s);

  protocol::Bus& bus_;
  core::SweepPath path_;
  protocol::Schedule schedule_;
  double dt_;
  core::Step step_ = 0;
  std::vector<core::AgentId> informed_;
  int replacements_ = 0;
  std::vector<core::AgentId> waiting_for_;
  int lookahead_;
  core::Step sent_through_ = -1;        ///< commands went out up to this step
  std::vector<core::AgentId> sent_to_;  ///< sorted: to these agents
  protocol::Membership membership_;
  std::function<bool(core::Step)> gate_;
  bool gated_ = false;
};

}  // namespace flockmap::leader
