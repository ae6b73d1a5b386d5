#include "flockmap/monitor/monitor_runner.hpp"

#include <utility>

namespace flockmap::monitor {

MonitorRunner::MonitorRunner(MonitorNode& node, protocol::Bus& bus,
                             const protocol::Schedule& schedule, std::vector<StepSink*> sinks)
    : node_(node), bus_(bus), schedule_(schedule), sinks_(std::move(sinks)) {}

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
  const std::vector<core::AgentId> members = bus_.members(t);
  StepInput in;
  in.step = t;
  in.leader = leader;
  std::vector<protocol::Pose> poses;
  poses.reserve(members.size());
  for (core::AgentId m : members) {
    const protocol::Pose* p = bus_.pose(m, t);
    if (p == nullptr) {
      waiting_for_.push_back(m);
      continue;
    }
    poses.push_back(*p);
  }
  if (!waiting_for_.empty()) return false;
  if (schedule_.senses(t)) {
    for (core::AgentId m : members) {
      const protocol::MeasurementReport* r = bus_.measurement(m, t);
      if (r == nullptr) {
        waiting_for_.push_back(m);
        continue;
      }
      in.measurements.push_back(r);
    }
    if (!waiting_for_.empty()) return false;
  }
  if (schedule_.publishes_estimate(t)) {
    for (core::AgentId m : members) {
      const protocol::EstimateReport* e = bus_.estimate(m, t);
      if (e == nullptr) {
        waiting_for_.push_back(m);
        continue;
      }
      in.estimates.push_back(e);
    }
    if (!waiting_for_.empty()) return false;
  }
  in.poses = &poses;
  last_row_ = node_.on_step(in);
  for (StepSink* s : sinks_) s->on_step(poses, *leader, last_row_);
  bus_.release_before(t + 1);
  ++step_;
  return true;
}

}  // namespace flockmap::monitor
