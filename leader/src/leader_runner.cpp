#include "flockmap/leader/leader_runner.hpp"

#include <algorithm>
#include <utility>

#include "flockmap/core/graph.hpp"

namespace flockmap::leader {

LeaderRunner::LeaderRunner(protocol::Bus& bus, core::SweepPath path,
                           const protocol::Schedule& schedule, double dt, int lookahead)
    : bus_(bus),
      path_(std::move(path)),
      schedule_(schedule),
      dt_(dt),
      lookahead_(std::max(0, lookahead)) {}

void LeaderRunner::send(core::AgentId a, core::Step s) {
  const core::Target target = path_.target_at(s, dt_);
  bus_.publish(protocol::LeaderCommand{a, s, target.q, target.p});
}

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

  // Commands up to step sent_through_ went ahead already to the agents in sent_to_ (below);
  // one chosen since gets those it has not had.
  for (core::AgentId a : informed_) {
    if (std::binary_search(sent_to_.begin(), sent_to_.end(), a)) continue;
    for (core::Step s = t; s <= std::max(t, sent_through_); ++s) send(a, s);
  }
  // The target does not depend on anything the agents do, so the commands of the next
  // `lookahead_` steps go now: an informed agent finds its command waiting instead of waiting
  // for the leader, which may itself be behind (it sees the agents' poses late, in tracks).
  // Who is informed then can change only if an agent is lost; a replacement gets its
  // commands above.
  const core::Step through = std::min<core::Step>(t + lookahead_, schedule_.steps - 1);
  for (core::Step s = std::max(t, sent_through_) + 1; s <= through; ++s) {
    for (core::AgentId a : informed_) send(a, s);
  }
  sent_through_ = std::max({sent_through_, through, t});
  sent_to_ = informed_;
  bus_.publish(protocol::LeaderState{t, target.q, target.p, informed_, path_.progress_at(t, dt_)});
  bus_.release_before(t);
  ++step_;
  return true;
}

}  // namespace flockmap::leader
