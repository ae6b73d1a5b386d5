#pragma once

#include <cstdint>
#include <set>
#include <vector>

#include "flockmap/core/types.hpp"

namespace flockmap::protocol {

using core::AgentId;
using core::Step;

/// The leader hands agent `from`'s informed role to agent `to` (-1: to no one) from step `at`
/// on: `from` follows the leader's commands up to step at - 1 and no longer, `to` from step
/// `at`. Decided by the leader only (an informed agent that leaves, or one whose role is
/// revoked), at a step that every command it has not yet sent to an informed agent can carry,
/// plus the membership delay K; every agent that knows of it repeats it in its poses until
/// then, as it does membership changes. So the agent taking the role knows of it at its
/// barrier of `at`, unless it suspected every holder for K-1 steps (docs/MEMBERSHIP.md).
struct Handover {
  AgentId from = -1;
  AgentId to = -1;
  Step at = 0;

  friend bool operator<(const Handover& a, const Handover& b) {
    if (a.at != b.at) return a.at < b.at;
    if (a.from != b.from) return a.from < b.from;
    return a.to < b.to;
  }
  friend bool operator==(const Handover& a, const Handover& b) {
    return a.from == b.from && a.to == b.to && a.at == b.at;
  }
};

/// The handovers one endpoint knows of: an agent's (learned from the leader's commands and
/// from poses) or the leader's (its own).
class Handovers {
 public:
  /// Adopts handovers heard at step `now` (by the command phase of `now`). One whose step this
  /// endpoint has passed is applied at its next step (due()); if it concerns `self` (it gives
  /// or takes the role) and its step is before `now`, it is counted late. Returns how many
  /// were new.
  int learn(const std::vector<Handover>& hs, Step now, AgentId self = -1);
  /// The leader's own decision.
  void add(const Handover& h) { all_.insert(h); }

  /// The handovers that take effect after step s: what a pose or a command of step s carries.
  std::vector<Handover> pending(Step s) const;
  /// Whether a handover of `a`'s role takes effect after step s.
  bool giving(AgentId a, Step s) const;
  /// The agents that take a role after step s.
  std::vector<AgentId> taking(Step s) const;
  /// The informed set of step s, from that of step `after` (< s): every handover with a step
  /// in (after, s] applied, in order. Sorted.
  std::vector<AgentId> roles_at(std::vector<AgentId> informed, Step after, Step s) const;

  /// The handovers to apply at step t that were not applied yet (those of steps up to t, and
  /// late ones), each once. @pre t >= the step of the last call.
  std::vector<Handover> due(Step t);

  /// Handovers concerning this endpoint learned after their step.
  std::uint64_t late() const { return late_; }
  const std::set<Handover>& all() const { return all_; }
  /// Forgets everything (an agent that left the swarm; it learns again when it rejoins).
  void clear();

 private:
  std::set<Handover> all_;
  Step applied_through_ = -1;
  std::vector<Handover> overdue_;
  std::uint64_t late_ = 0;
};

}  // namespace flockmap::protocol
