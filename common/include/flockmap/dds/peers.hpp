#pragma once

#include <chrono>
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
  /// Agents other than this one and those of `except` whose participant is discovered and
  /// has not gone.
  std::size_t agents_present_except(const std::set<core::AgentId>& except) const {
    std::size_t n = 0;
    for (core::AgentId a : present_) n += a != self_ && except.count(a) == 0 ? 1 : 0;
    return n;
  }
  /// Whether some agent other than this one and those in `except` has a live participant
  /// and is not suspected: one that can still take part in agreeing on a change.
  bool others_answer(const std::vector<core::AgentId>& except) const;
  /// Of `among`, the agents furthest behind (see DdsBus::laggards).
  std::vector<core::AgentId> laggards(const std::vector<core::AgentId>& among) const;
  /// An agent not in `among` (nor this one) whose participant is alive, suspected or not,
  /// that is further behind than every agent of `among`, or -1 (see DdsBus::behind_elsewhere).
  core::AgentId behind_elsewhere(const std::vector<core::AgentId>& among) const;
  /// Whether agent `a`'s process still runs, as its writers' DDS liveliness says (the
  /// consensus writer's: asserted by its loop about every second, kept while it waits too;
  /// see kRunningLease): `yes` if one of its writers is alive, `stopped` if every writer of
  /// it that this process has matched lost its liveliness at least kStoppedAfter ago (it is
  /// hung, paused, or cut off from us), `unknown` otherwise (none matched, or none asserted
  /// since it was matched: a writer that just came into our tiles).
  enum class Running { unknown, yes, stopped };
  /// The key running() and liveliness_changed() take for the leader's process (its writers of
  /// the leader topics), which has no agent id.
  static constexpr core::AgentId kLeader = -2;
  Running running(core::AgentId a, std::chrono::steady_clock::time_point now) const;
  /// The liveliness of `writer` (any key unique to it), one of agent `a`'s, changed as DDS
  /// reports it: `alive_change` and `not_alive_change` are the status's deltas for that writer
  /// (+1/0 asserted for the first time, +1/-1 asserted again, -1/+1 lost, -1/0 or 0/-1 no
  /// longer matched).
  void liveliness_changed(core::AgentId a, const std::string& writer, int alive_change,
                          int not_alive_change, std::chrono::steady_clock::time_point now);
  /// Forgets every writer's liveliness (a participant made anew matches the writers again).
  void forget_liveliness() { liveliness_.clear(); }
  /// How long every writer of an agent must have been without liveliness before it counts
  /// as stopped: a starved reader's timer may fire before it takes in an assertion waiting
  /// in its socket, and take it in a moment later.
  static constexpr std::chrono::milliseconds kStoppedAfter{1000};

  /// Every suspicion so far with its reason, in order (one that ended and came again is
  /// listed twice).
  const std::vector<std::pair<core::AgentId, std::string>>& losses() const { return losses_; }
  /// Suspicions that ended because the agent was heard from again.
  std::uint64_t returns() const { return returns_; }
  /// Whether a pose or an iterate of agent `a` has come (progressed()).
  bool heard_from(core::AgentId a) const { return progress_.count(a) > 0; }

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
  struct Liveliness {
    bool alive = false;
    std::chrono::steady_clock::time_point lost_at{};  ///< when it was lost (if not alive)
  };
  std::map<core::AgentId, std::map<std::string, Liveliness>> liveliness_;

  std::pair<core::Step, int> progress_of(core::AgentId a) const;  ///< (-1, -2): never heard
};

}  // namespace flockmap::dds
