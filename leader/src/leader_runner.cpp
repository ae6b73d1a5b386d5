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
  protocol::LeaderCommand c;
  c.recipient = a;
  c.step = s;
  c.q = target.q;
  c.p = target.p;
  c.handovers = handovers_.pending(s);
  // And the one that gave `a` the role: an agent that had not heard of it in time (all who
  // knew were suspected, or lost) learns so from its first command, and counts it late.
  const auto& all = handovers_.all();
  const auto gave = std::find_if(all.rbegin(), all.rend(), [&](const protocol::Handover& h) {
    return h.to == a && h.at <= s;
  });
  if (gave != all.rend()) c.handovers.push_back(*gave);
  bus_.publish(c);
}

void LeaderRunner::resume(core::Step step, std::vector<core::AgentId> informed,
                          const std::vector<protocol::Handover>& handovers) {
  step_ = step;
  // The flags say who followed a command at the poses' previous step: whatever a handover of
  // an earlier step changed is in them, or is put in now; one still to come is undone in
  // them (it takes effect at its step).
  for (const protocol::Handover& h : handovers) {
    handovers_.add(h);
    const bool done = h.at <= step;
    const core::AgentId out = done ? h.from : h.to, in = done ? h.to : h.from;
    informed.erase(std::remove(informed.begin(), informed.end(), out), informed.end());
    if (in >= 0) informed.push_back(in);
  }
  std::sort(informed.begin(), informed.end());
  informed.erase(std::unique(informed.begin(), informed.end()), informed.end());
  informed_ = informed;
  sent_through_ = step - 1;
  sent_to_ = recipients(sent_through_);
}

void LeaderRunner::revoke(core::AgentId a, core::Step step) { revoke_.emplace_back(a, step); }

std::vector<core::AgentId> LeaderRunner::recipients(core::Step s) const {
  return handovers_.roles_at(informed_, step_, s);
}

void LeaderRunner::hand_over(core::AgentId a, core::Step t, const protocol::Roster& roster) {
  // To the uninformed member closest to the target whose pose came (not one already taking a
  // role), from the first step whose command has not gone out yet to anyone, plus K: those
  // commands carry it to the informed agents, whose poses carry it to everyone for K - 1
  // steps, as membership changes travel.
  const std::vector<core::AgentId> taking = handovers_.taking(t);
  std::vector<core::AgentId> candidates;
  std::vector<core::Vec2> positions;
  for (const protocol::Pose* p : roster.present) {
    const auto in = [&](const std::vector<core::AgentId>& v) {
      return std::find(v.begin(), v.end(), p->agent) != v.end();
    };
    if (in(informed_) || in(taking)) continue;
    candidates.push_back(p->agent);
    positions.push_back(p->q);
  }
  const auto chosen = core::select_informed(candidates, positions, path_.target_at(t, dt_).q, 1);
  const core::Step at = std::max(t, sent_through_) + 1 + membership_.delay();
  handovers_.add(protocol::Handover{a, chosen.empty() ? -1 : chosen.front(), at});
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
  // their way out, or suspected).
  std::vector<core::AgentId> members;
  std::vector<core::Vec2> positions;
  members.reserve(roster.present.size());
  positions.reserve(roster.present.size());
  for (const protocol::Pose* p : roster.present) {
    members.push_back(p->agent);
    positions.push_back(p->q);
  }
  const core::Target target = path_.target_at(t, dt_);

  // The informed agents of step t: those of step t - 1, and the handovers of step t.
  informed_ = handovers_.roles_at(informed_, t - 1, t);
  if (schedule_.selects(t)) {
    informed_ = core::select_informed(members, positions, target.q, schedule_.informed);
  }

  // An informed agent on its way out of the agreed view (or out of it: the leader may learn
  // of a leave late) hands its role over; so does one whose role is revoked.
  for (core::AgentId a : informed_) {
    const bool leaving = !membership_.member(a, t) || membership_.leaving(a, t);
    if (leaving && !handovers_.giving(a, t)) {
      hand_over(a, t, roster);
      ++replacements_;
    }
  }
  for (auto it = revoke_.begin(); it != revoke_.end();) {
    if (it->second > t) {
      ++it;
      continue;
    }
    if (std::binary_search(informed_.begin(), informed_.end(), it->first) &&
        !handovers_.giving(it->first, t)) {
      hand_over(it->first, t, roster);
      ++revocations_;
    }
    it = revoke_.erase(it);  // done, or nothing to revoke
  }

  // Commands up to step sent_through_ went ahead already to the agents in sent_to_ (below);
  // one chosen since (at the selection step) gets those it has not had. A handover takes
  // effect only after sent_through_, so it never changes who those commands were for.
  for (core::AgentId a : recipients(t)) {
    if (std::binary_search(sent_to_.begin(), sent_to_.end(), a)) continue;
    for (core::Step s = t; s <= std::max(t, sent_through_); ++s) send(a, s);
  }
  // The target does not depend on anything the agents do, so the commands of the next
  // `lookahead_` steps go now: an informed agent finds its command waiting instead of waiting
  // for the leader, which may itself be behind (it sees the agents' poses late, in tracks).
  const core::Step through = std::min<core::Step>(t + lookahead_, schedule_.steps - 1);
  for (core::Step s = std::max(t, sent_through_) + 1; s <= through; ++s) {
    for (core::AgentId a : recipients(s)) send(a, s);
  }
  sent_through_ = std::max({sent_through_, through, t});
  sent_to_ = recipients(sent_through_);
  bus_.publish(protocol::LeaderState{t, target.q, target.p, informed_, path_.progress_at(t, dt_)});
  bus_.release_before(t);
  ++step_;
  return true;
}

}  // namespace flockmap::leader
