#pragma once

#include <cstdint>
#include <set>
#include <vector>

#include "flockmap/core/types.hpp"

namespace flockmap::protocol {

using core::AgentId;
using core::Step;

/// One change of the swarm's membership: `agent` leaves (or joins) from step `effective` on.
/// Whoever notices a loss or a request to join at step t proposes the change with effective
/// step t + delay; it then travels in every pose until it takes effect (SYSTEM.md, "Agreed
/// membership").
struct ViewChange {
  AgentId agent = 0;
  bool join = false;
  Step effective = 0;

  friend bool operator<(const ViewChange& a, const ViewChange& b) {
    // Applied in this order at one step: by agent, a leave before a join.
    if (a.effective != b.effective) return a.effective < b.effective;
    if (a.agent != b.agent) return a.agent < b.agent;
    return a.join < b.join;
  }
  friend bool operator==(const ViewChange& a, const ViewChange& b) {
    return a.agent == b.agent && a.join == b.join && a.effective == b.effective;
  }
};

/// The agreed members of every step, the same at every endpoint: the initial set, changed
/// only by ViewChanges at their effective steps. The rule every endpoint applies, over any
/// bus:
///   M(s) = M(s-1) minus the leaves effective at s, plus the joins effective at s.
/// A change proposed at step t takes effect at t + delay, and every endpoint repeats every
/// change it knows of in its poses until then; so an endpoint that, in each of those steps,
/// hears a pose from anyone who knew of it knows it in time (the argument and its one
/// assumption are in SYSTEM.md). One that learns of a change after the change's step counts
/// it as late() and applies it from its next step.
///
/// Besides the agreed view, an endpoint does not wait for members whose leave is already
/// agreed and pending (absent()): they are on their way out.
class Membership {
 public:
  /// @pre 0 <= every id of `initial` < capacity; delay >= 2.
  Membership(int capacity, int delay, std::vector<AgentId> initial, Step first_step = 0);

  int capacity() const { return capacity_; }
  int delay() const { return delay_; }

  /// The agreed members of step `s`, sorted. @pre s >= the last step asked for (views of
  /// earlier steps are folded away).
  const std::vector<AgentId>& members(Step s);
  bool member(AgentId a, Step s);
  /// Whether `a` is a member of step `s` by the changes known now, without folding the view
  /// forward (s may lie ahead; for s at or before the view's step, the view's answer).
  bool member_at(AgentId a, Step s) const;

  /// Adopts changes heard from another endpoint at step `now` (ones already known are
  /// ignored). Returns how many of them were new and late (effective <= now).
  int learn(const std::vector<ViewChange>& changes, Step now);
  /// Proposes that `a` leave / join from step now + delay(), unless a change of `a` to that
  /// effect is already pending. A join is also put after every leave of `a` that may still
  /// be proposed (see SYSTEM.md). Returns the change (effective < 0: nothing proposed).
  ViewChange propose_leave(AgentId a, Step now);
  ViewChange propose_join(AgentId a, Step now);

  /// The changes not yet in effect at step `s` (effective > s): what a pose of step s carries.
  /// Everything this endpoint proposed is announced from then on (see withdraw()).
  std::vector<ViewChange> announce(Step s);
  std::vector<ViewChange> pending(Step s) const;
  /// Takes back this endpoint's own proposal that `a` leave, if it has not been announced
  /// yet (the suspect answered before our next pose went out): no one else can know of it.
  /// Returns whether one was taken back.
  bool withdraw_leave(AgentId a);
  /// Own proposals not yet announced.
  const std::vector<ViewChange>& unannounced() const { return unannounced_; }
  /// Whether `a` is on its way out at step `s`: its next change after `s` is a leave (a join
  /// known to follow that leave does not bring it back before then).
  bool leaving(AgentId a, Step s) const;
  /// The step from which `a` is out of the view for good so far (its latest leave), or -1.
  Step left_at(AgentId a) const;

  /// The members once every change known has taken effect (the view this endpoint is
  /// heading to), sorted.
  std::vector<AgentId> eventual_members() const;

  /// The view of step `s` as a bit set (bit a of byte a/8), as poses carry it.
  std::vector<std::uint8_t> bits(Step s);
  static std::vector<AgentId> from_bits(const std::vector<std::uint8_t>& bits, int capacity);
  /// Of two rival views (the two sides of a partition that healed, each of which dropped the
  /// other), whether `theirs` goes on rather than `ours`: the larger one, or of two as large
  /// the one with the lowest id that is not in both. Sorted ids, as members() gives them.
  static bool prevails(const std::vector<AgentId>& theirs, const std::vector<AgentId>& ours);

  /// Compares another endpoint's view of step s (a pose's bits) with ours; counts a conflict.
  /// Returns whether they agree.
  bool check(const std::vector<std::uint8_t>& theirs, Step s);

  /// Changes learned after their effective step (agreement broken here; see SYSTEM.md).
  std::uint64_t late() const { return late_; }
  /// Poses whose view of their step differed from ours.
  std::uint64_t conflicts() const { return conflicts_; }
  /// Every change ever adopted, in the order they apply.
  const std::set<ViewChange>& history() const { return all_; }

 private:
  void advance_to(Step s);
  bool add(const ViewChange& c);

  int capacity_;
  int delay_;
  Step view_step_;                ///< members_ is the view of this step
  std::vector<AgentId> members_;  ///< sorted
  std::set<ViewChange> all_;      ///< every change known
  std::uint64_t late_ = 0;
  std::uint64_t conflicts_ = 0;
  std::vector<ViewChange> unannounced_;
};

class Bus;
struct Pose;

/// One endpoint's roll call at step t: the agreed members, whose poses have come, whom it no
/// longer waits for, and whom it still waits for. Learns the membership changes that the
/// poses carry. The same for the agents (self >= 0, its own pose included), the leader and
/// the monitor.
struct Roster {
  std::vector<AgentId> members;     ///< M(t), sorted
  std::vector<const Pose*> present;  ///< their poses of step t that have come, by id
  std::vector<AgentId> absent;      ///< members not waited for: suspected, or leaving
  std::vector<AgentId> waiting;     ///< members whose pose of step t has not come
  std::vector<AgentId> suspects;    ///< suspected and not yet leaving (absent or waiting)
  bool complete() const { return waiting.empty(); }
};
/// What a roll call does with a member it suspects that is not leaving: an agent or the leader
/// goes on without it (absent; an agent proposes that it leave), the monitor waits for it
/// (waiting) until the swarm agrees that it leaves or the endpoint gives up on it: a map that
/// silently lacked a member's samples would not be the swarm's map.
enum class Suspects { absent, waited_for };

/// @pre t >= the last step `m` was asked about. Pointers in `present` are the bus's (see Bus).
Roster take_roster(Membership& m, Bus& bus, Step t, bool check_views,
                   Suspects suspects = Suspects::absent);

/// Learns the changes that members' poses of steps after t carry (an observer that reads
/// tracks sees them well before it gets to the step). Returns whether one was new.
bool learn_ahead(Membership& m, Bus& bus, Step t);

}  // namespace flockmap::protocol
