#pragma once

#include <algorithm>
#include <functional>
#include <utility>
#include <vector>

#include "flockmap/core/path.hpp"
#include "flockmap/protocol/bus.hpp"
#include "flockmap/protocol/membership.hpp"
#include "flockmap/protocol/schedule.hpp"

namespace flockmap::leader {

/// The virtual leader (ALGORITHMS.md section 9): moves the target along the sweep, chooses
/// the informed agents (the k closest to the target at a selection step) and sends the
/// target to those agents only. Non-blocking, like AgentRunner.
///
/// The role moves only by an agreed protocol::Handover: when an informed agent is leaving the
/// agreed view (or has left it), or its role is revoked, the leader hands the role to the
/// uninformed member closest to the target, from a step late enough that every command it
/// has not yet sent carries the handover, plus K (the membership delay). Its commands of a
/// step go to the agents informed at that step, and carry every handover still to come.
class LeaderRunner {
 public:
  /// @pre bus outlives the runner. `lookahead`: at step t the commands of steps up to
  /// t + lookahead go out (the path does not depend on the agents), so that informed agents
  /// do not wait for a leader that sees their poses late.
  LeaderRunner(protocol::Bus& bus, core::SweepPath path, const protocol::Schedule& schedule,
               double dt, int lookahead = 1);

  /// Sends the commands of the next `steps` steps ahead from now on (see the constructor).
  void set_lookahead(int steps) { lookahead_ = std::max(0, steps); }

  /// May the leader start step t? (Default: always.) A process paces the swarm to its
  /// monitor with this: informed agents wait for the leader's command every step, and the
  /// others wait for them, so the whole swarm keeps within a window of the monitor.
  void set_gate(std::function<bool(core::Step)> may_start) { gate_ = std::move(may_start); }
  /// Whether the last poll() stopped at the gate.
  bool gated() const { return gated_; }

  /// A restarted leader takes over at step `step` with the informed set the agents report
  /// (their poses' informed flags): the target is a function of the step alone, so it goes
  /// on sending exactly what the lost one would have. @pre before the first poll().
  /// `handovers`: those the agents' poses carry (the informed flags may be a step behind
  /// them); the ones from `step` on are still to take effect.
  void resume(core::Step step, std::vector<core::AgentId> informed,
              const std::vector<protocol::Handover>& handovers = {});

  /// Revokes agent `a`'s informed role at the first step from `step` at which it holds it
  /// (an operator's decision, an agent about to leave): handed over as for a leaving agent.
  void revoke(core::AgentId a, core::Step step);

  bool poll();
  bool finished() const { return step_ >= schedule_.steps; }
  core::Step step() const { return step_; }
  const std::vector<core::AgentId>& informed() const { return informed_; }
  const core::SweepPath& path() const { return path_; }
  /// Agents whose pose the last poll() was waiting for.
  const std::vector<core::AgentId>& waiting_for() const { return waiting_for_; }
  const protocol::Membership& membership() const { return membership_; }
  /// Informed agents replaced because they left (or were leaving) the agreed view, and
  /// roles revoked, over the whole run.
  int replacements() const { return replacements_; }
  int revocations() const { return revocations_; }
  const protocol::Handovers& handovers() const { return handovers_; }

 private:
  bool advance();
  void send(core::AgentId a, core::Step s);
  void hand_over(core::AgentId a, core::Step t, const protocol::Roster& roster);
  std::vector<core::AgentId> recipients(core::Step s) const;

  protocol::Bus& bus_;
  core::SweepPath path_;
  protocol::Schedule schedule_;
  double dt_;
  core::Step step_ = 0;
  std::vector<core::AgentId> informed_;  ///< sorted: those of step step_ (or of the last step)
  protocol::Handovers handovers_;
  std::vector<std::pair<core::AgentId, core::Step>> revoke_;  ///< requested, not yet done
  int replacements_ = 0;
  int revocations_ = 0;
  std::vector<core::AgentId> waiting_for_;
  int lookahead_;
  core::Step sent_through_ = -1;        ///< commands went out up to this step
  std::vector<core::AgentId> sent_to_;  ///< sorted: to these agents
  protocol::Membership membership_;
  std::function<bool(core::Step)> gate_;
  bool gated_ = false;
};

}  // namespace flockmap::leader
