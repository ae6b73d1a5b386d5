#include "flockmap/leader/leader_runner.hpp"

#include <algorithm>
#include <utility>

#include "flockmap/core/graph.hpp"

namespace flockmap::leader {

LeaderRunner::LeaderRunner(protocol::Bus& bus, core::SweepPath path,
                           const protocol::Schedule& schedule, double dt)
    : bus_(bus), path_(std::move(path)), schedule_(schedule), dt_(dt) {}

bool LeaderRunner::poll() {
  bool progressed = false;
  waiting_for_.clear();
  while (advance()) {
    progressed = true;
    waiting_for_.clear();
  }
  return progressed;
}

bool LeaderRunner::advance() {
  if (finished()) return false;
  const core::Step t = step_;
  gated_ = gate_ && !gate_(t);
  if (gated_) return false;
  const std::vector<core::AgentId> members = bus_.members(t);
  std::vector<core::Vec2> positions;
  positions.reserve(members.size());
  for (core::AgentId m : members) {
    const protocol::Pose* p = bus_.pose(m, t);
    if (p == nullptr) {
      waiting_for_.push_back(m);
      continue;
    }
    positions.push_back(p->q);
  }
  if (!waiting_for_.empty()) return false;
  const core::Target target = path_.target_at(t, dt_);

  if (schedule_.selects(t)) {
    informed_ = core::select_informed(members, positions, target.q, schedule_.informed);
  }

  // An informed agent that is no longer a member is replaced by the closest uninformed ones.
  std::vector<core::AgentId> kept;
  for (core::AgentId a : informed_) {
    if (std::binary_search(members.begin(), members.end(), a)) kept.push_back(a);
  }
  if (kept.size() < informed_.size()) {
    std::vector<core::AgentId> candidates;
    std::vector<core::Vec2> candidate_positions;
    for (std::size_t i = 0; i < members.size(); ++i) {
      if (!std::binary_search(kept.begin(), kept.end(), members[i])) {
        candidates.push_back(members[i]);
        candidate_positions.push_back(positions[i]);
      }
    }
    const int missing = static_cast<int>(informed_.size() - kept.size());
    const auto chosen = core::select_informed(candidates, candidate_positions, target.q, missing);
    replacements_ += static_cast<int>(chosen.size());
    kept.insert(kept.end(), chosen.begin(), chosen.end());
    std::sort(kept.begin(), kept.end());
    informed_ = std::move(kept);
  }

  // Commands of step t went ahead to the agents informed at t-1 (below); only a newly chosen
  // agent still needs its own.
  for (core::AgentId a : informed_) {
    if (!std::binary_search(sent_ahead_.begin(), sent_ahead_.end(), a)) {
      bus_.publish(protocol::LeaderCommand{a, t, target.q, target.p});
    }
  }
  // The target of step t+1 does not depend on anything the agents do, so send it now: an
  // informed agent then finds its command waiting instead of waiting a round trip through
  // the leader every step. (Who is informed at t+1 can change only if an agent is lost; a
  // replacement gets its command at t+1, above.)
  sent_ahead_.clear();
  if (t + 1 < schedule_.steps) {
    const core::Target next = path_.target_at(t + 1, dt_);
    for (core::AgentId a : informed_) bus_.publish(protocol::LeaderCommand{a, t + 1, next.q, next.p});
    sent_ahead_ = informed_;
  }
  bus_.publish(protocol::LeaderState{t, target.q, target.p, informed_, path_.progress_at(t, dt_)});
  bus_.release_before(t);
  ++step_;
  return true;
}

}  // namespace flockmap::leader
