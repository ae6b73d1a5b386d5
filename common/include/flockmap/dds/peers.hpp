#pragma once

#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "flockmap/core/types.hpp"

namespace flockmap::dds {

/// The transport's failure detector: which participants it has seen and which have gone (by
/// participant name), which agents it suspects now and why, and how far each agent got. It
/// decides nothing by itself (a suspicion is local and ends when the agent is heard from);
/// who is a member of which step is the protocol's Membership.
class PeerTracker {
 public:
  /// `self`: this process's agent id (-1 if it is no agent); `agents`: ids 0 .. agents-1;
  /// `steps`: the run's, to tell an agent that finished from one that left early.
  PeerTracker(core::AgentId self, int agents, core::Step steps)
      : self_(self), agents_(agents), steps_(steps) {}

  /// A participant was discovered (or came back: a paused process resumed, a link healed).
  void participant_seen(const std::string& name, core::AgentId agent);
  /// It went: its lease ran out (`dropped`) or it left. An agent that left after its last
  /// step is done; one that did not, or whose lease ran out, is suspected.
  void participant_left(const std::string& name, core::AgentId agent, bool dropped);
  /// A sample of agent `a` was accepted: a suspicion of it ends.
  void heard(core::AgentId a);
  /// Agent `a` reached (step, round): a pose counts as round -1 of its step.
  void progressed(core::AgentId a, core::Step step, int round);
  /// Suspects `a` until it is heard from again; returns whether it was not suspected yet.
  bool suspect(core::AgentId a, const std::string& reason);

  bool suspected(core::AgentId a) const { return suspected_.count(a) > 0; }
  /// `a` is a member again (Bus::admitted): no longer suspected, without counting as heard.
  void pardon(core::AgentId a) { suspected_.erase(a); }
  bool seen(const std::string& name) const { return seen_.count(name) > 0; }
  bool gone(const std::string& name) const { return gone_.count(name) > 0; }
  int agents_seen() const { return agents_seen_; }
  /// Whether some agent other than this one and those in `except` has a live participant
  /// and is not suspected: one that can still take part in agreeing on a change.
  bool others_answer(const std::vector<core::AgentId>& except) const;
  /// Of `among`, the agents furthest behind (see DdsBus::laggards).
  std::vector<core::AgentId> laggards(const std::vector<core::AgentId>& among) const;
  /// An agent not in `among` (nor this one) whose participant is alive, suspected or not,
  /// that is further behind than every agent of `among`, or -1 (see DdsBus::behind_elsewhere).
  core::AgentId behind_elsewhere(const std::vector<core::AgentId>& among) const;
  /// Every suspicion so far with its reason, in order (one that ended and came again is
  /// listed twice).
  const std::vector<std::pair<core::AgentId, std::string>>& losses() const { return losses_; }
  /// Suspicions that ended because the agent was heard from again.
  std::uint64_t returns() const { return returns_; }

 private:
  core::AgentId self_;
  int agents_;
  core::Step steps_;
  std::set<std::string> seen_, gone_;
  int agents_seen_ = 0;
  std::set<core::AgentId> suspected_;
  std::set<core::AgentId> present_;  ///< agents whose participant is discovered and not gone
  std::uint64_t returns_ = 0;
  std::map<core::AgentId, core::Step> last_pose_step_;
  std::map<core::AgentId, std::pair<core::Step, int>> progress_;
  std::vector<std::pair<core::AgentId, std::string>> losses_;

  std::pair<core::Step, int> progress_of(core::AgentId a) const;  ///< (-1, -2): never heard
};

}  // namespace flockmap::dds
