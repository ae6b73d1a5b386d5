#include "flockmap/monitor/monitor_runner.hpp"

#include <algorithm>
#include <utility>

namespace flockmap::monitor {

MonitorRunner::MonitorRunner(MonitorNode& node, protocol::Bus& bus,
                             const protocol::Schedule& schedule, std::vector<StepSink*> sinks)
    : node_(node),
      bus_(bus),
      schedule_(schedule),
      sinks_(std::move(sinks)),
      membership_(std::max(schedule.capacity, schedule.agents), std::max(2, schedule.view_delay),
                  [&] {
                    std::vector<core::AgentId> ids;
                    for (core::AgentId a = 0; a < schedule.agents; ++a) ids.push_back(a);
                    return ids;
                  }()) {}

void MonitorRunner::resume(core::Step next, const std::vector<protocol::ViewChange>& history,
                           std::uint64_t late, std::vector<Gap> gaps) {
  // Replayed as known from the start (none is late here: they were on time, or counted late
  // where they were learned, which `late` carries).
  membership_.learn(history, -1);
  membership_.members(next);
  late_before_ = late;
  gaps_ = std::move(gaps);
  step_ = next;
  bus_.release_before(next);
}

bool MonitorRunner::poll() {
  bool progressed = false;
  waiting_for_.clear();
  while (advance()) {
    progressed = true;
    waiting_for_.clear();
  }
  return progressed;
}

void MonitorRunner::give_up(const std::vector<core::AgentId>& agents) {
  given_up_.insert(agents.begin(), agents.end());
}

void MonitorRunner::record_gap(core::AgentId a, core::Step t) {
  for (Gap& g : gaps_) {
    if (g.agent == a && (g.last == t || g.last + 1 == t)) {
      g.last = t;
      ++g.samples;
      return;
    }
  }
  gaps_.push_back(Gap{a, t, t, 1});
  std::sort(gaps_.begin(), gaps_.end(), [](const Gap& x, const Gap& y) {
    return std::make_pair(x.agent, x.first) < std::make_pair(y.agent, y.first);
  });
}

bool MonitorRunner::advance() {
  if (finished()) return false;
  const core::Step t = step_;
  const protocol::LeaderState* leader = bus_.leader_state(t);
  if (leader == nullptr) return false;
  const protocol::Roster roster =
      protocol::take_roster(membership_, bus_, t, false, protocol::Suspects::waited_for);
  std::vector<core::AgentId> skipped;  // samples gone without at this step, one entry each
  for (core::AgentId a : roster.waiting) {
    (given_up(a) ? skipped : waiting_for_).push_back(a);
  }
  if (!waiting_for_.empty()) return false;
  StepInput in;
  in.step = t;
  in.leader = leader;
  std::vector<protocol::Pose> poses;
  poses.reserve(roster.present.size());
  for (const protocol::Pose* p : roster.present) poses.push_back(*p);
  // The reports of the agents whose pose came: one whose leave the swarm has agreed on since
  // is not waited for (learned from the others' later poses, read once, if need be).
  bool read_ahead = false;
  auto agreed_leaving = [&](core::AgentId a) {
    if (membership_.leaving(a, t)) return true;
    if (std::exchange(read_ahead, true)) return false;
    return protocol::learn_ahead(membership_, bus_, t) && membership_.leaving(a, t);
  };
  auto gather = [&](auto lookup, auto& into) {
    for (const protocol::Pose& p : poses) {
      const auto* r = lookup(p.agent);
      if (r != nullptr) {
        into.push_back(r);
      } else if (agreed_leaving(p.agent)) {
        continue;
      } else if (given_up(p.agent)) {
        skipped.push_back(p.agent);
      } else {
        waiting_for_.push_back(p.agent);
      }
    }
    return waiting_for_.empty();
  };
  if (schedule_.senses(t) &&
      !gather([&](core::AgentId a) { return bus_.measurement(a, t); }, in.measurements)) {
    return false;
  }
  if (schedule_.publishes_estimate(t) &&
      !gather([&](core::AgentId a) { return bus_.estimate(a, t); }, in.estimates)) {
    return false;
  }
  for (core::AgentId a : skipped) record_gap(a, t);
  in.poses = &poses;
  last_row_ = node_.on_step(in);
  for (StepSink* s : sinks_) s->on_step(poses, *leader, last_row_);
  bus_.release_before(t + 1);
  ++step_;
  return true;
}

}  // namespace flockmap::monitor
