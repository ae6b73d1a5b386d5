#pragma once

#include "flockmap/agent/agent_node.hpp"
#include "flockmap/protocol/bus.hpp"
#include "flockmap/protocol/schedule.hpp"

namespace flockmap::agent {

/// Drives an AgentNode through the lock-step protocol over a Bus. poll() never blocks: it
/// does everything the received samples allow and returns; the owner calls it again when
/// something new has arrived (the in-memory swarm: round-robin; a process: after a wait).
///
/// Per step t: publish pose(t); wait for pose(t) of every member; at a selection step, take
/// the leader's command if one came and announce it, then wait until min(k, members)
/// announcements are in; at a sensing step, measure and run `rounds` consensus rounds,
/// waiting each round for the neighbours' iterates only; publish the fused map when due;
/// if informed, wait for the leader's command of step t; control and integrate.
///
/// A member the bus reports lost while we wait is no longer waited for (the transport
/// decides; the in-memory bus never loses anyone). An agent the leader chooses after a loss
/// takes its first command when it arrives.
class AgentRunner {
 public:
  enum class Phase { pose, poses, roles, iterates, command, finished };

  /// @pre node and bus outlive the runner.
  AgentRunner(AgentNode& node, protocol::Bus& bus, const protocol::Schedule& schedule);

  /// Advances as far as possible; true if anything happened.
  bool poll();

  bool finished() const { return phase_ == Phase::finished; }
  core::Step step() const { return step_; }
  Phase phase() const { return phase_; }
  int round() const { return round_; }
  /// The members of the current step.
  const std::vector<core::AgentId>& members() const { return members_; }
  /// The agents whose samples the last poll() was waiting for (empty: waiting for the leader,
  /// or not waiting).
  const std::vector<core::AgentId>& waiting_for() const { return waiting_for_; }

 private:
  bool advance();
  void start_sensing_or_control();
  void enter_command_phase();

  AgentNode& node_;
  protocol::Bus& bus_;
  protocol::Schedule schedule_;
  Phase phase_ = Phase::pose;
  core::Step step_ = 0;
  int round_ = 0;
  bool announced_ = false;
  std::vector<core::AgentId> members_;
  std::vector<core::AgentId> waiting_for_;
};

const char* to_string(AgentRunner::Phase p);

}  // namespace flockmap::agent
