#include "flockmap/agent/agent_runner.hpp"

#include <algorithm>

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
    case AgentRunner::Phase::finished:
      return "finished";
  }
  return "?";
}

AgentRunner::AgentRunner(AgentNode& node, protocol::Bus& bus, const protocol::Schedule& schedule)
    : node_(node), bus_(bus), schedule_(schedule) {
  if (schedule_.steps <= 0) phase_ = Phase::finished;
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
}  // namespace

bool AgentRunner::advance() {
  const core::Step t = step_;
  switch (phase_) {
    case Phase::pose:
      bus_.publish(node_.pose(t));
      members_ = bus_.members(t);
      phase_ = Phase::poses;
      return true;

    case Phase::poses: {
      members_ = bus_.members(t);  // shrinks if a peer is lost while we wait
      std::vector<protocol::Pose> poses;
      poses.reserve(members_.size());
      for (core::AgentId m : members_) {
        const protocol::Pose* p = bus_.pose(m, t);
        if (p == nullptr) {
          waiting_for_.push_back(m);
          continue;
        }
        poses.push_back(*p);
      }
      if (!waiting_for_.empty()) return false;
      node_.observe_poses(poses);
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
          bus_.publish(protocol::RoleAnnouncement{node_.id(), t});
          announced_ = true;
        }
      }
      members_ = bus_.members(t);
      const auto expected =
          std::min<std::size_t>(static_cast<std::size_t>(schedule_.informed), members_.size());
      // Announcements count whoever made them: another agent may hold a different view of
      // who is lost (a lease that ran out here and not there), and an informed agent it has
      // dropped still announced, while the leader, which did not drop it, chooses nobody
      // in its place.
      std::size_t count = 0;
      for (core::AgentId a = 0; a < schedule_.agents; ++a) count += bus_.role(a, t) ? 1 : 0;
      if (count < expected) return false;
      start_sensing_or_control();
      return true;
    }

    case Phase::iterates: {
      const std::vector<core::AgentId> live = bus_.members(t);
      std::vector<const protocol::Iterate*> received;
      received.reserve(node_.neighbours().size());
      for (core::AgentId n : node_.neighbours()) {
        if (!contains(live, n)) continue;  // lost during this step: go on without it
        const protocol::Iterate* it = bus_.iterate(n, t, round_);
        if (it == nullptr) {
          waiting_for_.push_back(n);
          continue;
        }
        received.push_back(it);
      }
      if (!waiting_for_.empty()) return false;
      node_.consensus_round(received, round_);
      ++round_;
      if (round_ < schedule_.rounds) {
        bus_.publish(node_.iterate(t, round_));
      } else {
        node_.finish_consensus();
        enter_command_phase();
      }
      return true;
    }

    case Phase::command: {
      const protocol::LeaderCommand* c = nullptr;
      if (!node_.informed()) {
        // Chosen after an informed agent was lost: the leader's first command has come.
        if (const protocol::LeaderCommand* first = bus_.leader_command(t))
          node_.become_informed(*first);
      }
      if (node_.informed()) {
        c = bus_.leader_command(t);
        if (c == nullptr) return false;
      }
      node_.control(c);
      bus_.release_before(t);
      ++step_;
      phase_ = step_ >= schedule_.steps ? Phase::finished : Phase::pose;
      return true;
    }

    case Phase::finished:
      return false;
  }
  return false;
}

void AgentRunner::start_sensing_or_control() {
  const core::Step t = step_;
  if (schedule_.senses(t) && schedule_.rounds > 0) {
    bus_.publish(node_.sense(t));
    round_ = 0;
    bus_.publish(node_.iterate(t, 0));
    phase_ = Phase::iterates;
  } else {
    if (schedule_.senses(t)) {
      bus_.publish(node_.sense(t));
      node_.finish_consensus();
    }
    enter_command_phase();
  }
}

void AgentRunner::enter_command_phase() {
  if (schedule_.publishes_estimate(step_)) bus_.publish(node_.estimate_report(step_));
  phase_ = Phase::command;
}

}  // namespace flockmap::agent
