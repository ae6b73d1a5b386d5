#pragma once

#include <cstdint>
#include <vector>

#include "flockmap/core/consensus.hpp"
#include "flockmap/core/measurement.hpp"
#include "flockmap/core/types.hpp"
#include "flockmap/protocol/handover.hpp"
#include "flockmap/protocol/membership.hpp"

/// The messages of the lock-step protocol, in core types. Every transport (the in-memory bus
/// of the reference, DDS in the processes) carries exactly these; the IDL mirrors them.
namespace flockmap::protocol {

using core::AgentId;
using core::Step;
using core::Vec2;

/// Each agent, every step, before anything else: where it is.
struct Pose {
  AgentId agent = 0;
  Step step = 0;
  Vec2 q = Vec2::Zero();
  Vec2 p = Vec2::Zero();
  bool informed = false;  ///< the agent followed a leader command at an earlier step
  /// The sender's agreed view of step `step` (Membership::bits) and the membership changes it
  /// knows of that are still to take effect (Membership::pending).
  std::vector<std::uint8_t> view;
  std::vector<ViewChange> changes;
  /// The handovers of the informed role the sender knows of that take effect after `step`.
  std::vector<Handover> handovers;
};

/// Each agent, every consensus round of a sensing step: its filter state at that round.
struct Iterate {
  AgentId agent = 0;
  Step step = 0;
  std::int32_t round = 0;
  std::int32_t degree = 0;     ///< |N(t)| of the sender
  /// N(t) of the sender, sorted: a receiver uses the iterate only if it is listed (mutual
  /// inclusion keeps the weights symmetric when two agents' views of step t differ).
  std::vector<AgentId> neighbours;
  /// Sorted: members the sender does not use the iterates of at this step although they may
  /// count it as a neighbour (it went on without their poses, suspecting them, or left them
  /// out during the step). The iterate reaches them too, and a receiver listed here leaves
  /// the sender out as well: over DDS an iterate reaches only the agents it names, so one
  /// that is not named would wait for it for ever.
  std::vector<AgentId> without;
  double sensing_range = 1.0;  ///< r_s of the sender (weight design 1 needs it)
  core::ConsensusState cells;
};

/// Leader to one informed agent, every step: the virtual target.
struct LeaderCommand {
  AgentId recipient = 0;
  Step step = 0;
  Vec2 q = Vec2::Zero();
  Vec2 p = Vec2::Zero();
  /// Every handover of the informed role decided and taking effect after `step`: the agent
  /// giving its role stops following at its step, and repeats it in its poses.
  std::vector<Handover> handovers;
};

/// An agent that received its first leader command at a selection step says so, so that
/// every agent knows when the informed set of that step is complete (the leader itself never
/// talks to uninformed agents).
///
/// With join_at >= 0 it is instead a request to join the swarm (again) from step join_at: an
/// agent started into a running swarm, or one the others dropped while it did not answer.
struct RoleAnnouncement {
  AgentId agent = 0;
  Step step = 0;
  Step join_at = -1;
};

/// Leader to the monitor and tools, every step.
struct LeaderState {
  Step step = 0;
  Vec2 q = Vec2::Zero();
  Vec2 p = Vec2::Zero();
  std::vector<AgentId> informed;  ///< sorted
  double progress = 0.0;          ///< fraction of the path covered
};

/// Each agent, every sensing step: what it measured (for the centralised baseline).
struct MeasurementReport {
  AgentId agent = 0;
  Step step = 0;
  std::vector<core::Measurement> cells;
};

/// Each agent, every few steps: its fused map (known cells only, sorted by cell).
struct EstimateReport {
  AgentId agent = 0;
  Step step = 0;
  std::vector<core::CellEstimate> cells;
};

}  // namespace flockmap::protocol
