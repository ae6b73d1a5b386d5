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
      lookahead_(std::max(0, lookahead)),
      membership_(std::max(schedule.capacity, schedule.agents), std::max(2, schedule.view_delay),
                  [&] {
                    std::vector<core::AgentId> ids;
                    for (core::AgentId a = 0; a < schedule.agents; ++a) ids.push_back(a);
                    return ids;
                  }()) {}

void LeaderRunner::send(core::AgentId a, core::Step s) {
  const core::Target target = path_.target_at(s, dt_);
  bus_.publish(protocol::LeaderCommand{a, s, target.q, target.p});
}

void LeaderRunner::resume(core::Step step, std::vector<core::AgentId> informed) {
  step_ = step;
  std::sort(informed.begin(), informed.end());
  informed_ = informed;
  sent_to_ = informed_;
  sent_through_ = step - 1;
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
  const protocol::Roster roster = protocol::take_roster(membership_, bus_, t, false);
  if (!roster.complete()) {
    waiting_for_ = roster.waiting;
    return false;
  }
  // Informed agents are chosen among the members whose pose came (the absent ones are on
  // their way out, or suspected); an informed member stays informed until it leaves the
  // agreed view, so the leader and the agent never disagree on its role for longer.
  std::vector<core::AgentId> members;
  std::vector<core::Vec2> positions;
  members.reserve(roster.present.size());
  positions.reserve(roster.present.size());
  for (const protocol::Pose* p : roster.present) {
    members.push_back(p->agent);
    positions.push_back(p->q);
  }
  const core::Target target = path_.target_at(t, dt_);

  if (schedule_.selects(t)) {
    informed_ = core::select_informed(members, positions, target.q, schedule_.informed);
  }

  // An informed agent that is no longer a member is replaced by the closest uninformed ones.
  std::vector<core::AgentId> kept;
  for (core::AgentId a : informed_) {
    if (std::binary_search(roster.members.begin(), roster.members.end(), a)) kept.push_back(a);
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
