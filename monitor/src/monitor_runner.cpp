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
                           std::uint64_t late) {
  // Replayed as known from the start (none is late here: they were on time, or counted late
  // where they were learned, which `late` carries).
  membership_.learn(history, -1);
  membership_.members(next);
  late_before_ = late;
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

bool MonitorRunner::advance() {
  if (finished()) return false;
  const core::Step t = step_;
  const protocol::LeaderState* leader = bus_.leader_state(t);
  if (leader == nullptr) return false;
  const protocol::Roster roster = protocol::take_roster(membership_, bus_, t, false);
  if (!roster.complete()) {
    waiting_for_ = roster.waiting;
    return false;
  }
  StepInput in;
  in.step = t;
  in.leader = leader;
  std::vector<protocol::Pose> poses;
  poses.reserve(roster.present.size());
  for (const protocol::Pose* p : roster.present) poses.push_back(*p);
  // The reports of the agents whose pose came; one that is suspected since is not waited for.
  auto gather = [&](auto lookup, auto& into) {
    for (const protocol::Pose& p : poses) {
      const auto* r = lookup(p.agent);
      if (r != nullptr) {
        into.push_back(r);
      } else if (!bus_.suspected(p.agent) && !membership_.leaving(p.agent, t)) {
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
  in.poses = &poses;
  last_row_ = node_.on_step(in);
  for (StepSink* s : sinks_) s->on_step(poses, *leader, last_row_);
  bus_.release_before(t + 1);
  ++step_;
  return true;
}

}  // namespace flockmap::monitor
