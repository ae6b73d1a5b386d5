#include "flockmap/agent/agent_runner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace flockmap::agent {

const char* to_string(AgentRunner::Phase p) {
  switch (p) {
    case AgentRunner::Phase::pose:
      return "pose";
    case AgentRunner::Phase::poses:
      return "waiting for poses";
    case AgentRunner::Phase::roles:
      return "waiting for role announcements";
    case AgentRunner::Phase::iterates:
      return "waiting for consensus iterates";
    case AgentRunner::Phase::command:
      return "waiting for the leader's command";
    case AgentRunner::Phase::joining:
      return "asking to join the swarm";
    case AgentRunner::Phase::finished:
      return "finished";
  }
  return "?";
}

AgentRunner::AgentRunner(AgentNode& node, protocol::Bus& bus, const protocol::Schedule& schedule,
                         bool join)
    : node_(node),
      bus_(bus),
      schedule_(schedule),
      membership_(std::max(schedule.capacity, schedule.agents), std::max(2, schedule.view_delay),
                  [&] {
                    std::vector<core::AgentId> ids;
                    for (core::AgentId a = 0; a < schedule.agents; ++a) ids.push_back(a);
                    return ids;
                  }()) {
  if (schedule_.steps <= 0) {
    phase_ = Phase::finished;
  } else if (join) {
    phase_ = Phase::joining;
  }
}

bool AgentRunner::poll() {
  bool progressed = false;
  waiting_for_.clear();
  while (advance()) {
    progressed = true;
    waiting_for_.clear();
  }
  return progressed;
}

namespace {
bool contains(const std::vector<core::AgentId>& sorted, core::AgentId a) {
  return std::binary_search(sorted.begin(), sorted.end(), a);
}
bool has_change(const std::vector<protocol::ViewChange>& changes, core::AgentId a, bool join) {
  return std::any_of(changes.begin(), changes.end(),
                     [&](const protocol::ViewChange& c) { return c.agent == a && c.join == join; });
}
bool in_bits(const std::vector<std::uint8_t>& bits, core::AgentId a) {
  const auto byte = static_cast<std::size_t>(a / 8);
  return byte < bits.size() && ((bits[byte] >> (a % 8)) & 1u) != 0;
}
}  // namespace

void AgentRunner::publish_pose() {
  // A suspect that answered again before this pose goes out is not proposed after all: a
  // cascade (we waited on it while it waited on the one that really stopped) does not cost
  // the swarm a member. It costs the map the lock-step: we went on without the suspect at
  // the step we proposed its leave, and that is counted (went_without()) for the results.
  std::vector<protocol::ViewChange> answered;
  for (const protocol::ViewChange& c : membership_.unannounced()) {
    if (!c.join && !bus_.suspected(c.agent)) answered.push_back(c);
  }
  for (const protocol::ViewChange& c : answered) {
    if (membership_.withdraw_leave(c.agent)) {
      went_without_.push_back({c.agent, c.effective - membership_.delay()});
    }
  }
  protocol::Pose p = node_.pose(step_);
  p.view = membership_.bits(step_);
  p.changes = membership_.announce(step_);
  p.handovers = handovers_.pending(step_);
  bus_.publish(p);
}

bool AgentRunner::dropped_by_others() {
  // Our own view first (changes we learned), then what the others have gone on to since.
  const core::AgentId self = node_.id();
  if (membership_.leaving(self, step_) || !membership_.member(self, step_)) return true;
  for (core::AgentId a = 0; a < membership_.capacity(); ++a) {
    if (a == self) continue;
    const protocol::Pose* p = bus_.latest_pose(a);
    if (p == nullptr) continue;
    if (membership_.member(a, step_) && !membership_.leaving(a, step_)) {
      // One of ours went on without us.
      if (p->step > step_ && (!in_bits(p->view, self) || has_change(p->changes, self, false))) {
        return true;
      }
    } else if (rival_prevails(*p)) {
      ++rival_yields_;  // the caller leaves the swarm at once
      return true;
    }
  }
  return false;
}

bool AgentRunner::rival_prevails(const protocol::Pose& p) {
  // A peer we dropped that went on past its leave as a member of a view without us: the two
  // sides of a partition that healed (each dropped the other; their step counts are their
  // own, so this does not ask for a later step). One side must give way and join the other.
  const core::AgentId self = node_.id();
  const core::Step left = membership_.left_at(p.agent);
  if (left < 0 || p.step < left || in_bits(p.view, self) || !in_bits(p.view, p.agent)) {
    return false;
  }
  // Ours as it will be: we may not have reached our own leaves of them yet (an agent stuck
  // since the partition on a sample that was lost).
  const auto theirs = protocol::Membership::from_bits(p.view, membership_.capacity());
  return protocol::Membership::prevails(theirs, membership_.eventual_members());
}

void AgentRunner::leave_swarm() {
  node_.leave_role();
  handovers_.clear();
  taking_role_ = false;
  bus_.renew();
  left_step_ = step_;
  join_at_ = -1;
  phase_ = Phase::joining;
}

void AgentRunner::take_join_requests() {
  const core::Step t = step_;
  const int delay = membership_.delay();
  for (core::AgentId a = 0; a < membership_.capacity(); ++a) {
    if (a == node_.id()) continue;
    const protocol::RoleAnnouncement* r = bus_.join_request(a);
    if (r == nullptr || r->join_at < t + delay) continue;  // too late to agree on: it asks again
    if (membership_.member(a, t) && !membership_.leaving(a, t)) continue;
    const core::Step left = membership_.left_at(a);
    if (left >= 0 && r->join_at < left + delay) continue;  // see Membership::propose_join
    membership_.learn({protocol::ViewChange{a, true, r->join_at}}, t);
  }
}

bool AgentRunner::advance_join() {
  // The newest pose of anyone else tells where the swarm is.
  const core::AgentId self = node_.id();
  const protocol::Pose* ref = nullptr;
  for (core::AgentId a = 0; a < membership_.capacity(); ++a) {
    if (a == self) continue;
    const protocol::Pose* p = bus_.latest_pose(a);
    if (p != nullptr && (ref == nullptr || p->step > ref->step)) ref = p;
  }
  if (ref == nullptr) return false;  // nobody heard yet
  const int delay = membership_.delay();
  if (join_at_ >= 0) {
    // Admitted? A member's pose of join_at_ - 1 carries the join if the swarm took it.
    for (core::AgentId a = 0; a < membership_.capacity(); ++a) {
      if (a == self) continue;
      const protocol::Pose* p = bus_.pose(a, join_at_ - 1);
      if (p == nullptr || !in_bits(p->view, a)) continue;
      if (std::find(p->changes.begin(), p->changes.end(),
                    protocol::ViewChange{self, true, join_at_}) == p->changes.end()) {
        join_at_ = -1;  // not taken in time: ask again
        break;
      }
      membership_ = protocol::Membership(membership_.capacity(), delay,
                                         protocol::Membership::from_bits(p->view,
                                                                         membership_.capacity()),
                                         join_at_ - 1);
      membership_.learn(p->changes, join_at_ - 1);
      handovers_.learn(p->handovers, join_at_);
      // What this agent held against the members is about before its join: it may have
      // been paused, and a process that resumes finds every lease it held run out at once
      // (DdsBus::reopen). Kept, those suspicions became leaves proposed at once: measured, a
      // resumed agent dropped two healthy members three steps after its join (1 of 8 runs of
      // dds_pause_rejoin). They are suspected again only for what they fail to send now.
      for (core::AgentId other = 0; other < membership_.capacity(); ++other) {
        if (other != self) bus_.admitted(other);
      }
      steps_out_ += join_at_ - left_step_;
      ++joins_;
      step_ = join_at_;
      join_at_ = -1;
      phase_ = Phase::pose;
      return true;
    }
    if (join_at_ >= 0 && ref->step < join_at_) return false;  // wait for the swarm to get there
    join_at_ = -1;  // the swarm went past without us: ask again
  }
  // Just after a beacon step: the members' poses of join_at - 1 reach us wherever we are.
  const core::Step at = schedule_.join_step_from(ref->step + 2 * delay);
  if (at >= schedule_.steps) {
    // The run ends before the swarm could take us in.
    steps_out_ += schedule_.steps - left_step_;
    phase_ = Phase::finished;
    return true;
  }
  join_at_ = at;
  bus_.publish(protocol::RoleAnnouncement{self, ref->step, at});
  bus_.release_before(ref->step - 2 * delay);
  return true;
}

void AgentRunner::give_up(const std::vector<core::AgentId>& agents) {
  if (!agents.empty()) go_alone_ = true;
}

bool AgentRunner::advance() {
  const core::Step t = step_;
  // Stuck: perhaps because the others dropped us while we did not answer (they no longer
  // wait for us, and what we wait for may never come). Checked only when stuck: it reads the
  // newest pose of everyone.
  auto stuck = [this] {
    if (!dropped_by_others()) return false;
    leave_swarm();
    return true;
  };
  switch (phase_) {
    case Phase::joining:
      return advance_join();

    case Phase::pose:
      publish_pose();
      phase_ = Phase::poses;
      return true;

    case Phase::poses: {
      roster_ = protocol::take_roster(membership_, bus_, t, true);
      distant_now_ = skip_distant(t);
      if (roster_.present.size() > 1) go_alone_ = false;  // someone answers: not alone
      if (roster_.present.size() <= 1 && suspects_every_other() && !go_alone_) {
        // Every other member suspected, and no pose of this step from one: wait for them
        // (give_up()). Those we already proposed to leave count: the others' poses of the
        // step may have come before they went silent, and we proposed at once.
        if (stuck()) return true;
        if (alone_step_ != t) ++steps_alone_;
        alone_step_ = t;
        waiting_for_.clear();
        for (core::AgentId a : roster_.members) {
          if (a != node_.id()) waiting_for_.push_back(a);
        }
        return false;
      }
      for (core::AgentId s : roster_.suspects) membership_.propose_leave(s, t);
      if (!roster_.complete()) {
        if (stuck()) return true;
        waiting_for_ = roster_.waiting;
        return false;
      }
      // Out of the agreed view, or on the way out, or the others went on without us (their
      // newer poses say so): a paused agent coming back can find every sample of a step it
      // still needed, and must not go on as a member that no one else counts.
      if (dropped_by_others()) {
        leave_swarm();
        return true;
      }
      take_join_requests();
      distant_ += distant_now_;
      others_ += roster_.members.size() - 1;
      std::vector<protocol::Pose> poses;
      poses.reserve(roster_.present.size());
      for (const protocol::Pose* p : roster_.present) {
        handovers_.learn(p->handovers, t, node_.id());
        poses.push_back(*p);
      }
      node_.observe_poses(poses);
      if (observer_) observer_(node_.id(), t, poses);
      excluded_.clear();
      // Members we go on without although they may have our pose and count us as a
      // neighbour: our iterates must tell them that we leave them out (Iterate::without).
      left_out_ = roster_.suspects;
      if (schedule_.selects(t)) {
        announced_ = false;
        phase_ = Phase::roles;
      } else {
        start_sensing_or_control();
      }
      return true;
    }

    case Phase::roles: {
      if (!announced_ && !node_.informed()) {
        if (const protocol::LeaderCommand* c = bus_.leader_command(t)) {
          node_.become_informed(*c);
          bus_.publish(protocol::RoleAnnouncement{node_.id(), t, -1});
          announced_ = true;
        }
      }
      const auto expected = std::min<std::size_t>(static_cast<std::size_t>(schedule_.informed),
                                                  roster_.present.size());
      // Announcements count whoever made them: another agent may hold a different view of
      // who is absent, and an informed agent it does not wait for still announced.
      std::size_t count = 0;
      for (core::AgentId a = 0; a < membership_.capacity(); ++a) count += bus_.role(a, t) ? 1 : 0;
      if (count < expected) return stuck();
      start_sensing_or_control();
      return true;
    }

    case Phase::iterates: {
      std::vector<const protocol::Iterate*> received;
      received.reserve(node_.neighbours().size());
      for (core::AgentId n : node_.neighbours()) {
        if (contains(excluded_, n)) continue;
        const protocol::Iterate* it = bus_.iterate(n, t, round_);
        if (it == nullptr) {
          if (membership_.leaving(n, t) || bus_.suspected(n)) {
            // Gone during this step: left out of the rest of its rounds.
            membership_.propose_leave(n, t);
            excluded_.insert(std::upper_bound(excluded_.begin(), excluded_.end(), n), n);
            // It may still be there and use ours: from our next iterate on it leaves us out
            // too (the round it may already have used stays one-sided).
            // (Not in it yet: it sent us its pose of the step, and is excluded only once.)
            left_out_.insert(std::upper_bound(left_out_.begin(), left_out_.end(), n), n);
            continue;
          }
          waiting_for_.push_back(n);
          continue;
        }
        if (!contains(it->neighbours, node_.id()) || contains(it->without, node_.id())) {
          // n did not take us for a neighbour at this step (its view differed), or went on
          // without us: neither side uses the other's iterates, so the weights stay symmetric.
          excluded_.insert(std::upper_bound(excluded_.begin(), excluded_.end(), n), n);
          continue;
        }
        received.push_back(it);
      }
      if (!waiting_for_.empty()) {
        if (!stuck()) return false;
        waiting_for_.clear();
        return true;
      }
      node_.consensus_round(received, round_);
      ++round_;
      if (round_ < schedule_.rounds) {
        publish_iterate(t, round_);
      } else {
        node_.finish_consensus();
        enter_command_phase();
      }
      return true;
    }

    case Phase::command: {
      take_handovers(t);
      const protocol::LeaderCommand* c = nullptr;
      if (!node_.informed()) {
        // A handover names us from this step (we wait for its command), or the leader's
        // first command has come (the one who would have told us of the handover was lost).
        if (const protocol::LeaderCommand* first = bus_.leader_command(t)) {
          node_.become_informed(*first);
        } else if (taking_role_) {
          return stuck();
        }
      }
      taking_role_ = false;
      if (node_.informed()) {
        c = bus_.leader_command(t);
        if (c == nullptr) return stuck();
        handovers_.learn(c->handovers, t, node_.id());
      }
      node_.control(c);
      bus_.release_before(t);
      ++step_;
      for (const protocol::ViewChange& vc : membership_.history()) {
        if (vc.join && vc.effective == step_ && vc.agent != node_.id()) bus_.admitted(vc.agent);
      }
      phase_ = step_ >= schedule_.steps ? Phase::finished : Phase::pose;
      return true;
    }

    case Phase::finished:
      return false;
  }
  return false;
}

bool AgentRunner::suspects_every_other() {
  bool others = false;
  for (core::AgentId a : roster_.members) {
    if (a == node_.id()) continue;
    if (!bus_.suspected(a)) return false;
    others = true;
  }
  return others;
}

std::size_t AgentRunner::skip_distant(core::Step t) {
  // Every agent moves at most d = max_speed dt per step (core::integrate clamps it), so a
  // member j whose latest pose is of step s and farther than r + |t - s| d from our position
  // of t is farther than r at t (triangle inequality): not a neighbour, whatever its pose of
  // t says. We do not wait for it, and the neighbour set is the one the lock-step would give
  // (AgentNode::observe_poses keeps only those within r). The reach is widened by a relative
  // 1e-9 against rounding. A pose of a later step bounds j's position at t as well: j may
  // be ahead of us, its pose of t gone from its writer's history before our readers were
  // there to take it (we rejoined), and waiting for that pose would be waiting for good.
  // So does the latest pose of j up to t, which with neighbour-only poses (LocalityPlan)
  // need not be the latest: j, far ahead and far away, sent us its beacons of later steps
  // but not its pose of t, which went only to the tiles around it then.
  // Not at step 0 (there is no earlier pose).
  const AgentConfig& c = node_.config();
  const double d = wait_step_reach_ >= 0.0 ? wait_step_reach_ : c.max_speed * c.dt;
  if (t == 0 || !std::isfinite(d) || roster_.waiting.empty()) return 0;
  const core::Vec2 q = node_.kinematics().q;
  const auto before = roster_.waiting.size();
  roster_.waiting.erase(
      std::remove_if(roster_.waiting.begin(), roster_.waiting.end(),
                     [&](core::AgentId j) {
                       auto far = [&](const protocol::Pose* p) {
                         if (p == nullptr || p->step == t) return false;
                         const auto steps = static_cast<double>(std::abs(t - p->step));
                         const double reach = (c.comm_range + steps * d) * (1 + 1e-9);
                         return (p->q - q).squaredNorm() > reach * reach;
                       };
                       const protocol::Pose* latest = bus_.latest_pose(j);
                       if (!far(latest) && !far(bus_.pose_at_or_before(j, t))) return false;
                       // Its pose is not read at this step: what it announces is learned here.
                       if (latest != nullptr) membership_.learn(latest->changes, t);
                       return true;
                     }),
      roster_.waiting.end());
  return before - roster_.waiting.size();
}

void AgentRunner::take_handovers(core::Step t) {
  // Once per step: from step `at` the agent giving its role no longer follows the leader, and
  // the one taking it waits for the leader's command.
  for (const protocol::Handover& h : handovers_.due(t)) {
    if (h.from == node_.id()) node_.leave_role();
    if (h.to == node_.id() && !node_.informed()) taking_role_ = true;
  }
}

void AgentRunner::start_sensing_or_control() {
  const core::Step t = step_;
  if (schedule_.senses(t) && schedule_.rounds > 0) {
    bus_.publish(node_.sense(t));
    round_ = 0;
    publish_iterate(t, 0);
    phase_ = Phase::iterates;
  } else {
    if (schedule_.senses(t)) {
      bus_.publish(node_.sense(t));
      node_.finish_consensus();
    }
    enter_command_phase();
  }
}

void AgentRunner::publish_iterate(core::Step t, int round) {
  protocol::Iterate it = node_.iterate(t, round);
  it.without = left_out_;
  bus_.publish(it);
}

void AgentRunner::enter_command_phase() {
  if (schedule_.publishes_estimate(step_)) bus_.publish(node_.estimate_report(step_));
  phase_ = Phase::command;
}

}  // namespace flockmap::agent
