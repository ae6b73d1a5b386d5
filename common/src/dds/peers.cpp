#include "flockmap/dds/peers.hpp"

#include <algorithm>

#include <spdlog/spdlog.h>

namespace flockmap::dds {

void PeerTracker::participant_seen(const std::string& name, core::AgentId agent) {
  if (seen_.insert(name).second && agent >= 0 && agent < agents_) ++agents_seen_;
  gone_.erase(name);  // it came back (a paused process resumed, a link healed)
  if (agent >= 0) {
    present_.insert(agent);
    heard(agent);
  }
}

void PeerTracker::participant_left(const std::string& name, core::AgentId agent, bool dropped) {
  gone_.insert(name);
  if (agent >= 0) present_.erase(agent);
  if (agent < 0 || agent >= agents_ || agent == self_) return;
  // An agent that sent its last step and left in good order is done, not lost (it waited
  // for its samples to be acknowledged before leaving). One that stopped answering (its
  // lease ran out: killed, crashed, cut off) or left early is lost.
  const auto last = last_pose_step_.find(agent);
  const bool finished = last != last_pose_step_.end() && last->second >= steps_ - 1;
  if (dropped) {
    suspect(agent, "its DDS participant stopped answering (lease expired)");
  } else if (!finished) {
    suspect(agent, "its DDS participant left before the end of the run");
  }
}

bool PeerTracker::others_answer(const std::vector<core::AgentId>& except) const {
  return std::any_of(present_.begin(), present_.end(), [&](core::AgentId a) {
    return a != self_ && !suspected(a) && std::find(except.begin(), except.end(), a) == except.end();
  });
}

void PeerTracker::heard(core::AgentId a) {
  if (suspected_.erase(a) > 0) {
    ++returns_;
    spdlog::info("flockmap-agent-{} answers again", a);
  }
}

void PeerTracker::progressed(core::AgentId a, core::Step step, int round) {
  if (round < 0) {
    auto& last = last_pose_step_[a];
    last = std::max(last, step);
  }
  auto& p = progress_[a];
  p = std::max(p, std::make_pair(step, round));
}

bool PeerTracker::suspect(core::AgentId a, const std::string& reason) {
  if (!suspected_.insert(a).second) return false;
  spdlog::warn("flockmap-agent-{}: {}", a, reason);
  losses_.emplace_back(a, reason);
  return true;
}

std::pair<core::Step, int> PeerTracker::progress_of(core::AgentId a) const {
  const auto it = progress_.find(a);
  return it == progress_.end() ? std::pair<core::Step, int>{-1, -2} : it->second;
}

core::AgentId PeerTracker::behind_elsewhere(const std::vector<core::AgentId>& among) const {
  if (among.empty()) return -1;
  auto oldest = progress_of(among.front());
  for (core::AgentId a : among) oldest = std::min(oldest, progress_of(a));
  // Suspected ones count too: we may have given up on a hung agent (and gone on) while those
  // we wait for still wait on it, their own timeouts running later than ours (CI: a hung
  // agent's neighbour, waiting on it and on another, was dropped by an agent that had).
  for (core::AgentId a : present_) {
    if (a == self_ || std::find(among.begin(), among.end(), a) != among.end()) continue;
    // Only one at most a step behind: those we wait for wait on it (a stall spreads a hop a
    // round); one long behind left the swarm's steps (a hung agent whose leave was agreed).
    const auto p = progress_of(a);
    if (progress_.count(a) > 0 && p < oldest && p.first + 1 >= oldest.first) return a;
  }
  return -1;
}

std::vector<core::AgentId> PeerTracker::laggards(const std::vector<core::AgentId>& among) const {
  auto of = [&](core::AgentId a) { return progress_of(a); };
  std::vector<core::AgentId> out;
  if (among.empty()) return out;
  auto oldest = of(among.front());
  for (core::AgentId a : among) oldest = std::min(oldest, of(a));
  for (core::AgentId a : among) {
    if (of(a) == oldest) out.push_back(a);
  }
  return out;
}

void PeerTracker::liveliness_changed(core::AgentId a, const std::string& writer,
                                     int alive_change, int not_alive_change,
                                     std::chrono::steady_clock::time_point now) {
  auto& writers = liveliness_[a];
  if (alive_change > 0) {
    writers[writer] = Liveliness{true, {}};
  } else if (alive_change < 0 && not_alive_change > 0) {
    writers[writer] = Liveliness{false, now};
  } else if (alive_change < 0 || not_alive_change < 0) {
    writers.erase(writer);
  }
  if (writers.empty()) liveliness_.erase(a);
}

PeerTracker::Running PeerTracker::running(core::AgentId a,
                                          std::chrono::steady_clock::time_point now) const {
  const auto it = liveliness_.find(a);
  if (it == liveliness_.end()) return Running::unknown;
  bool stopped = true;
  for (const auto& [writer, l] : it->second) {
    if (l.alive) return Running::yes;
    stopped = stopped && now - l.lost_at >= kStoppedAfter;
  }
  return stopped ? Running::stopped : Running::unknown;
}

}  // namespace flockmap::dds
