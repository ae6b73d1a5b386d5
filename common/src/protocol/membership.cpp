#include "flockmap/protocol/membership.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "flockmap/protocol/bus.hpp"

namespace flockmap::protocol {

Membership::Membership(int capacity, int delay, std::vector<AgentId> initial, Step first_step)
    : capacity_(capacity), delay_(delay), view_step_(first_step), members_(std::move(initial)) {
  if (delay_ < 2) throw std::invalid_argument("membership delay must be at least 2 steps");
  std::sort(members_.begin(), members_.end());
  members_.erase(std::unique(members_.begin(), members_.end()), members_.end());
  for (AgentId a : members_) {
    if (a < 0 || a >= capacity_) {
      throw std::invalid_argument("agent " + std::to_string(a) + " is beyond the capacity " +
                                  std::to_string(capacity_));
    }
  }
}

namespace {
// Applies the changes [first, last) to the sorted `members`, in their order.
template <class It>
void apply(std::vector<AgentId>& members, It first, It last) {
  for (auto it = first; it != last; ++it) {
    const auto pos = std::lower_bound(members.begin(), members.end(), it->agent);
    const bool in = pos != members.end() && *pos == it->agent;
    if (it->join && !in) members.insert(pos, it->agent);
    if (!it->join && in) members.erase(pos);
  }
}
}  // namespace

void Membership::advance_to(Step s) {
  if (s <= view_step_) return;
  // Changes with effective step in (view_step_, s], in their order (leave before join).
  apply(members_, all_.lower_bound(ViewChange{-1, false, view_step_ + 1}),
        all_.lower_bound(ViewChange{-1, false, s + 1}));
  view_step_ = s;
}

std::vector<AgentId> Membership::eventual_members() const {
  std::vector<AgentId> out = members_;
  apply(out, all_.lower_bound(ViewChange{-1, false, view_step_ + 1}), all_.end());
  return out;
}

bool Membership::member_at(AgentId a, Step s) const {
  bool in = std::binary_search(members_.begin(), members_.end(), a);
  if (s <= view_step_) return in;
  for (auto it = all_.lower_bound(ViewChange{-1, false, view_step_ + 1});
       it != all_.end() && it->effective <= s; ++it) {
    if (it->agent == a) in = it->join;
  }
  return in;
}

const std::vector<AgentId>& Membership::members(Step s) {
  advance_to(s);
  return members_;
}

bool Membership::member(AgentId a, Step s) {
  const auto& m = members(s);
  return std::binary_search(m.begin(), m.end(), a);
}

bool Membership::add(const ViewChange& c) { return all_.insert(c).second; }

int Membership::learn(const std::vector<ViewChange>& changes, Step now) {
  int late = 0;
  for (ViewChange c : changes) {
    if (c.agent < 0 || c.agent >= capacity_) continue;  // the wire checks; never trust it twice
    if (all_.count(c) > 0) continue;
    if (c.effective <= view_step_) {
      // Too late to apply where the others did: apply it at our next step (and say so).
      ++late_;
      ++late;
      add(c);  // known (no second count), though folded past
      add(ViewChange{c.agent, c.join, view_step_ + 1});
    } else {
      if (c.effective <= now) ++late;
      add(c);
    }
  }
  return late;
}

bool Membership::leaving(AgentId a, Step s) const {
  // The next change of `a` after s decides: an agent that left at once asks to join again, so
  // a slow endpoint can know of its leave and of its return while still before both.
  for (auto it = all_.lower_bound(ViewChange{-1, false, s + 1}); it != all_.end(); ++it) {
    if (it->agent == a) return !it->join;
  }
  return false;
}

Step Membership::left_at(AgentId a) const {
  Step at = -1;
  for (const ViewChange& c : all_) {
    if (c.agent == a && !c.join) at = c.effective;
  }
  return at;
}

ViewChange Membership::propose_leave(AgentId a, Step now) {
  ViewChange c{a, false, now + delay_};
  if (a < 0 || a >= capacity_ || leaving(a, now)) return ViewChange{a, false, -1};
  if (add(c)) unannounced_.push_back(c);
  return c;
}

bool Membership::withdraw_leave(AgentId a) {
  for (auto it = unannounced_.begin(); it != unannounced_.end(); ++it) {
    if (it->agent == a && !it->join) {
      all_.erase(*it);
      unannounced_.erase(it);
      return true;
    }
  }
  return false;
}

std::vector<ViewChange> Membership::announce(Step s) {
  unannounced_.clear();
  return pending(s);
}

ViewChange Membership::propose_join(AgentId a, Step now) {
  if (a < 0 || a >= capacity_) return ViewChange{a, true, -1};
  // Pending join already?
  for (auto it = all_.lower_bound(ViewChange{-1, false, now + 1}); it != all_.end(); ++it) {
    if (it->agent == a && it->join) return ViewChange{a, true, -1};
  }
  // A leave of `a` is proposed only while `a` is a member; the latest one known takes effect
  // at L, so any other one proposed before L takes effect before L + delay. A join at or after
  // L + delay cannot be undone by one of them.
  const Step left = left_at(a);
  ViewChange c{a, true, std::max(now + delay_, left < 0 ? now + delay_ : left + delay_)};
  if (add(c)) unannounced_.push_back(c);
  return c;
}

std::vector<ViewChange> Membership::pending(Step s) const {
  return {all_.lower_bound(ViewChange{-1, false, s + 1}), all_.end()};
}

std::vector<std::uint8_t> Membership::bits(Step s) {
  std::vector<std::uint8_t> out(static_cast<std::size_t>((capacity_ + 7) / 8), 0);
  for (AgentId a : members(s)) {
    out[static_cast<std::size_t>(a / 8)] |= static_cast<std::uint8_t>(1u << (a % 8));
  }
  return out;
}

std::vector<AgentId> Membership::from_bits(const std::vector<std::uint8_t>& bits, int capacity) {
  std::vector<AgentId> out;
  for (AgentId a = 0; a < capacity && static_cast<std::size_t>(a / 8) < bits.size(); ++a) {
    if ((bits[static_cast<std::size_t>(a / 8)] >> (a % 8)) & 1u) out.push_back(a);
  }
  return out;
}

bool Membership::prevails(const std::vector<AgentId>& theirs, const std::vector<AgentId>& ours) {
  if (theirs.size() != ours.size()) return theirs.size() > ours.size();
  // The first difference of the two sorted lists is the lowest id in one of them only.
  const auto diff = std::mismatch(theirs.begin(), theirs.end(), ours.begin());
  return diff.first != theirs.end() && *diff.first < *diff.second;
}

namespace {
Roster take_roster_once(Membership& m, Bus& bus, Step t, bool check_views, Suspects suspects) {
  Roster r;
  r.members = m.members(t);
  r.present.reserve(r.members.size());
  for (AgentId a : r.members) {
    if (m.leaving(a, t)) {
      r.absent.push_back(a);
    } else if (const Pose* p = bus.pose(a, t)) {
      m.learn(p->changes, t);
      if (check_views) m.check(p->view, t);
      r.present.push_back(p);
    } else if (bus.suspected(a)) {
      (suspects == Suspects::absent ? r.absent : r.waiting).push_back(a);
      r.suspects.push_back(a);
    } else {
      r.waiting.push_back(a);
    }
  }
  return r;
}
}  // namespace

bool Membership::check(const std::vector<std::uint8_t>& theirs, Step s) {
  const auto mine = bits(s);
  if (theirs == mine) return true;
  ++conflicts_;
  return false;
}

bool learn_ahead(Membership& m, Bus& bus, Step t) {
  const auto known = m.history().size();
  for (AgentId a = 0; a < m.capacity(); ++a) {
    // Only from the members that the agents learn from (take_roster ignores the poses of one
    // that is leaving or out, and with them its proposals): what the swarm does not adopt,
    // an observer must not either. One that joins later is heard once the observer gets there.
    const Pose* p = bus.latest_pose(a);
    if (p == nullptr || p->step <= t) continue;
    if (!m.member_at(a, p->step) || m.leaving(a, p->step)) continue;
    m.learn(p->changes, t);
  }
  return m.history().size() != known;
}

Roster take_roster(Membership& m, Bus& bus, Step t, bool check_views, Suspects suspects) {
  Roster r = take_roster_once(m, bus, t, check_views, suspects);
  if (r.complete()) return r;
  // Waiting: perhaps for a member whose leave the others have agreed on since.
  return learn_ahead(m, bus, t) ? take_roster_once(m, bus, t, check_views, suspects) : r;
}

}  // namespace flockmap::protocol
