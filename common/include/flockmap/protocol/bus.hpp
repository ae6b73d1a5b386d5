#pragma once

#include <vector>

#include "flockmap/protocol/messages.hpp"

namespace flockmap::protocol {

/// One endpoint's view of the swarm's communication: what it can send and what it has
/// received so far. The agent, leader and monitor logic talk only through this, so the same
/// code runs over the in-memory bus (the reference) and over DDS (the processes).
///
/// Lookups never block: they return nullptr until the sample has arrived. Returned pointers
/// stay valid until release_before() passes their step or the next publish/receive on this
/// endpoint, whichever comes first; callers copy what they keep.
class Bus {
 public:
  virtual ~Bus() = default;

  virtual void publish(const Pose& m) = 0;
  virtual void publish(const Iterate& m) = 0;
  virtual void publish(const LeaderCommand& m) = 0;
  virtual void publish(const RoleAnnouncement& m) = 0;
  virtual void publish(const LeaderState& m) = 0;
  virtual void publish(const MeasurementReport& m) = 0;
  virtual void publish(const EstimateReport& m) = 0;

  virtual const Pose* pose(AgentId agent, Step step) = 0;
  /// The pose of `agent` with the highest step received so far (never released), or nullptr.
  virtual const Pose* latest_pose(AgentId agent) = 0;
  /// The pose of `agent` with the highest step up to `step` received, including one of a
  /// step already released (the latest such is kept), or nullptr. Default: none known.
  virtual const Pose* pose_at_or_before(AgentId /*agent*/, Step /*step*/) { return nullptr; }
  virtual const Iterate* iterate(AgentId agent, Step step, int round) = 0;
  /// The command addressed to this endpoint for `step` (agents only).
  virtual const LeaderCommand* leader_command(Step step) = 0;
  virtual bool role(AgentId agent, Step step) = 0;
  virtual const LeaderState* leader_state(Step step) = 0;
  /// The latest request of agent `a` to join the swarm, or nullptr.
  virtual const RoleAnnouncement* join_request(AgentId agent) = 0;
  virtual const MeasurementReport* measurement(AgentId agent, Step step) = 0;
  virtual const EstimateReport* estimate(AgentId agent, Step step) = 0;

  /// The transport's failure detector: whether this endpoint now takes agent `a` for gone
  /// (its participant stopped answering, or it sent nothing we waited for in a long time).
  /// Local and revocable: true again turns false when `a` is heard from. It decides nothing
  /// by itself: an endpoint that suspects a member stops waiting for it and proposes that it
  /// leave; who is a member of which step is the protocol's agreed rule (Membership).
  virtual bool suspected(AgentId agent) = 0;

  /// This endpoint found itself dropped by the others and is about to ask to join again: a
  /// transport that keeps per-peer state (reliable DDS) starts it afresh. Default: nothing.
  virtual void renew() {}

  /// Agent `a` is a member again from this endpoint's current step (its join took effect, or
  /// this endpoint's own did): what the failure detector held against it before is about an
  /// earlier membership and is dropped; it is suspected again only for what it does (or fails
  /// to do) from now. (Over DDS a member can learn of a join from the others' poses before it
  /// hears the joiner itself, and held the lease that ran out before as a suspicion: it
  /// dropped the joiner again at once.) Default: nothing (a failure detector without memory).
  virtual void admitted(AgentId /*a*/) {}

  /// Samples of steps before `step` are no longer needed by this endpoint.
  virtual void release_before(Step step) = 0;
};

}  // namespace flockmap::protocol
