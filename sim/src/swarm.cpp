#include "flockmap/sim/swarm.hpp"

#include <algorithm>
#include <chrono>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "flockmap/agent/factory.hpp"
#include "flockmap/monitor/results.hpp"
#include "flockmap/scenario/schedule.hpp"

namespace flockmap::sim {


InProcessSwarm::InProcessSwarm(const scenario::Scenario& s, std::vector<monitor::StepSink*> sinks)
    : scenario_(s),
      grid_(s.make_grid()),
      truth_(std::make_shared<const std::vector<double>>(grid_.sample(*s.make_field()))),
      schedule_(scenario::make_schedule(s)),
      hub_(std::max(s.agents.capacity, s.agents.count)) {
  hub_.set_locality(scenario::make_locality(s));
  const std::vector<core::Vec2> starts = s.start_positions();
  for (core::AgentId id = 0; id < s.agents.count; ++id) {
    agents_.push_back(
        agent::make_simulated_agent(s, id, starts[static_cast<std::size_t>(id)], grid_, truth_));
    agent_runners_.push_back(
        std::make_unique<agent::AgentRunner>(*agents_.back(), hub_.agent(id), schedule_));
  }
  slots_.resize(agents_.size());
  leader_ = std::make_unique<leader::LeaderRunner>(hub_.leader(), s.make_path(), schedule_, s.dt);
  monitor_node_ = std::make_unique<monitor::MonitorNode>(grid_, *truth_, s.agents.comm_range);
  monitor_runner_ = std::make_unique<monitor::MonitorRunner>(*monitor_node_, hub_.monitor(),
                                                             schedule_, std::move(sinks));
}

InProcessSwarm::~InProcessSwarm() = default;

void InProcessSwarm::observe_poses(const agent::AgentRunner::PoseObserver& f) {
  pose_observer_ = f;
  for (auto& r : agent_runners_) configure(*r);
}

void InProcessSwarm::set_wait_step_reach(double d) {
  wait_step_reach_ = d;
  for (auto& r : agent_runners_) configure(*r);
}

void InProcessSwarm::configure(agent::AgentRunner& r) const {
  r.set_pose_observer(pose_observer_);
  if (wait_step_reach_ >= 0.0) r.set_wait_step_reach(wait_step_reach_);
}

bool InProcessSwarm::all_finished() const {
  for (std::size_t i = 0; i < agent_runners_.size(); ++i) {
    if (!slots_[i].crashed && !agent_runners_[i]->finished()) return false;
  }
  return monitor_runner_->finished() && leader_->finished();
}

void InProcessSwarm::check_link_fault(const Fault& f) const {
  const auto count = static_cast<core::AgentId>(agents_.size());
  auto bad = [](const std::string& why) { throw std::invalid_argument("fault: " + why); };
  if (f.passes <= 0) bad("a link fault needs passes > 0");
  if (f.kind == Fault::Kind::partition) {
    std::vector<core::AgentId> g = f.group;
    std::sort(g.begin(), g.end());
    if (g.empty() || std::unique(g.begin(), g.end()) != g.end()) {
      bad("a partition needs a group of distinct agents");
    }
    for (core::AgentId a : g) {
      if (a < 0 || a >= count) bad("no agent " + std::to_string(a) + " in the swarm");
    }
    // The leader and the monitor stay with the other side: it must be the larger one, or
    // they would follow a view that the swarm gives up when the partition heals.
    if (2 * g.size() >= static_cast<std::size_t>(count)) {
      bad("a partition's group must be a minority of the agents");
    }
    return;
  }
  if (f.agent < 0 || f.agent >= count || f.peer < 0 || f.peer >= count || f.peer == f.agent) {
    bad("a link needs two distinct agents of the swarm");
  }
  if (f.kind == Fault::Kind::delay && f.hold <= 0) bad("a delay needs hold > 0");
}

void InProcessSwarm::add_fault(const Fault& f) {
  const auto capacity = std::max(scenario_.agents.capacity, scenario_.agents.count);
  if (f.kind == Fault::Kind::cut || f.kind == Fault::Kind::cut_one_way ||
      f.kind == Fault::Kind::delay || f.kind == Fault::Kind::partition) {
    check_link_fault(f);
    // The ends of the links read their own copies of the samples from the start.
    if (f.kind == Fault::Kind::partition) {
      hub_.watch(InMemoryHub::kObserver);
      for (core::AgentId a = 0; a < hub_.capacity(); ++a) hub_.watch(a);
    } else {
      hub_.watch(f.agent);
      hub_.watch(f.peer);
    }
    link_faults_.push_back(f);
    return;
  }
  if (f.kind == Fault::Kind::revoke) {
    if (f.agent < 0 || static_cast<std::size_t>(f.agent) >= agents_.size()) {
      throw std::invalid_argument("fault: agent " + std::to_string(f.agent) +
                                  " is not in the swarm");
    }
    leader_->revoke(f.agent, f.step);
    return;
  }
  if (f.agent < 0 || f.agent >= capacity) {
    throw std::invalid_argument("fault: no agent " + std::to_string(f.agent) +
                                " within the capacity " + std::to_string(capacity));
  }
  if (f.kind == Fault::Kind::join) {
    if (static_cast<std::size_t>(f.agent) < agents_.size()) {
      throw std::invalid_argument("fault: agent " + std::to_string(f.agent) +
                                  " is already in the swarm");
    }
    // Slots up to f.agent (a joining id may leave gaps: those never start).
    while (agents_.size() <= static_cast<std::size_t>(f.agent)) {
      const auto id = static_cast<core::AgentId>(agents_.size());
      const core::Vec2 start = id == f.agent && f.at ? *f.at : agent::start_position(scenario_, id);
      agents_.push_back(agent::make_simulated_agent(scenario_, id, start, grid_, truth_));
      agent_runners_.push_back(std::make_unique<agent::AgentRunner>(
          *agents_.back(), hub_.agent(id), schedule_, true));
      configure(*agent_runners_.back());
      slots_.emplace_back();
      slots_.back().started = false;
      slots_.back().crashed = id != f.agent;  // a gap: never there
    }
  } else if (static_cast<std::size_t>(f.agent) >= agents_.size()) {
    throw std::invalid_argument("fault: agent " + std::to_string(f.agent) + " is not in the swarm");
  }
  slots_[static_cast<std::size_t>(f.agent)].faults.push_back(f);
}

core::Step InProcessSwarm::swarm_step() const {
  core::Step swarm = -1;
  for (std::size_t j = 0; j < agent_runners_.size(); ++j) {
    if (slots_[j].started && !slots_[j].crashed) swarm = std::max(swarm, agent_runners_[j]->step());
  }
  return swarm;
}

void InProcessSwarm::start_link_faults() {
  for (auto it = link_faults_.begin(); it != link_faults_.end();) {
    const Fault& f = *it;
    const bool due = f.kind == Fault::Kind::partition
                         ? swarm_step() >= f.step
                         : agent_runners_[static_cast<std::size_t>(f.agent)]->step() >= f.step;
    if (!due) {
      ++it;
      continue;
    }
    if (f.kind == Fault::Kind::cut) hub_.cut(f.agent, f.peer, f.passes);
    if (f.kind == Fault::Kind::cut_one_way) hub_.cut_one_way(f.agent, f.peer, f.passes);
    if (f.kind == Fault::Kind::delay) hub_.delay(f.agent, f.peer, f.hold, f.passes);
    if (f.kind == Fault::Kind::partition) {
      // Every link between the group and the rest (the other agents, the leader, the monitor).
      std::vector<int> rest{InMemoryHub::kObserver};
      for (core::AgentId a = 0; a < hub_.capacity(); ++a) {
        if (std::find(f.group.begin(), f.group.end(), a) == f.group.end()) rest.push_back(a);
      }
      for (core::AgentId g : f.group) {
        for (int r : rest) hub_.cut(g, r, f.passes);
      }
    }
    it = link_faults_.erase(it);
  }
}

bool InProcessSwarm::poll_agent(std::size_t i) {
  SlotState& slot = slots_[i];
  auto& runner = *agent_runners_[i];
  const auto id = static_cast<core::AgentId>(i);
  if (slot.crashed) return false;
  if (!slot.started) {
    // Starts once the swarm's members have reached the join step.
    const core::Step swarm = swarm_step();
    for (const Fault& f : slot.faults) {
      if (f.kind == Fault::Kind::join && swarm >= f.step) slot.started = true;
    }
    if (!slot.started) return false;
  }
  if (slot.paused_until >= 0) {
    if (pass_ < slot.paused_until) return false;
    slot.paused_until = -1;
    hub_.set_down(id, false);
  }
  for (const Fault& f : slot.faults) {
    if (f.kind == Fault::Kind::crash && runner.step() >= f.step && !runner.joining()) {
      slot.crashed = true;
      hub_.set_down(id, true);
      return false;
    }
  }
  if (slot.next_pause < slot.faults.size()) {
    const Fault& f = slot.faults[slot.next_pause];
    if (f.kind != Fault::Kind::pause) {
      ++slot.next_pause;
    } else if (runner.step() >= f.step) {
      ++slot.next_pause;
      slot.paused_until = pass_ + f.passes;
      hub_.set_down(id, true);
      return false;
    }
  }
  return runner.poll();
}

std::string InProcessSwarm::describe_stall() const {
  std::ostringstream out;
  out << "the in-process swarm stalled (protocol error):";
  for (std::size_t i = 0; i < agent_runners_.size(); ++i) {
    const auto& r = *agent_runners_[i];
    out << " agent " << i << " at step " << r.step() << " " << agent::to_string(r.phase());
    if (r.phase() == agent::AgentRunner::Phase::iterates) out << " (round " << r.round() << ")";
    if (!r.waiting_for().empty()) {
      out << " for";
      for (core::AgentId a : r.waiting_for()) out << " " << a;
    }
    if (slots_[i].crashed) out << " (stopped)";
    if (hub_.suspected(static_cast<core::AgentId>(i))) out << " (suspected)";
    out << ";";
  }
  out << " pass " << pass_ << ";";
  out << " leader at step " << leader_->step() << "; monitor at step " << monitor_runner_->step();
  return out.str();
}

bool InProcessSwarm::run_until(core::Step steps) {
  while (!all_finished() && monitor_runner_->step() < steps) one_pass();
  return all_finished();
}

bool InProcessSwarm::run_passes(long passes) {
  for (long i = 0; i < passes && !all_finished(); ++i) one_pass();
  return all_finished();
}

void InProcessSwarm::one_pass() {
  start_link_faults();
  bool progressed = false;
  if (shuffle_) {
    // Slots 0..N-1 are the agents, N the leader, N+1 the monitor; Fisher-Yates each pass.
    const std::size_t n = agent_runners_.size();
    std::vector<std::size_t> order(n + 2);
    std::iota(order.begin(), order.end(), std::size_t{0});
    for (std::size_t i = order.size() - 1; i > 0; --i) {
      std::swap(order[i], order[shuffle_->next_u64() % (i + 1)]);
    }
    for (std::size_t slot : order) {
      const bool p = slot < n    ? poll_agent(slot)
                     : slot == n ? leader_->poll()
                                 : monitor_runner_->poll();
      progressed = p || progressed;
    }
  } else {
    for (std::size_t i = 0; i < agent_runners_.size(); ++i) {
      progressed = poll_agent(i) || progressed;
    }
    progressed = leader_->poll() || progressed;
    progressed = monitor_runner_->poll() || progressed;
  }
  if (hub_.pump() > 0) progressed = true;
  ++pass_;
  if (hub_.tick() > 0) progressed = true;
  if (!progressed) {
    // Waiting for the failure detector, a held sample, a link to heal, a pause or a joiner
    // is not a stall.
    bool waiting = hub_.changes_pending();
    for (const SlotState& slot : slots_) {
      waiting = waiting || slot.paused_until >= 0;
    }
    // Waiting only for agents it suspects (the monitor, for agents whose leave no one will
    // announce; an agent that suspects every other member): give up on them, as the DDS
    // loop does after its timeout.
    auto only_suspects = [](const std::vector<core::AgentId>& stuck, protocol::Bus& bus) {
      return !stuck.empty() && std::all_of(stuck.begin(), stuck.end(), [&](core::AgentId a) {
        return bus.suspected(a);
      });
    };
    if (!waiting && only_suspects(monitor_runner_->waiting_for(), hub_.monitor())) {
      monitor_runner_->give_up(monitor_runner_->waiting_for());
      waiting = true;
    }
    for (std::size_t i = 0; !waiting && i < agent_runners_.size(); ++i) {
      auto& r = *agent_runners_[i];
      if (only_suspects(r.waiting_for(), hub_.agent(static_cast<core::AgentId>(i)))) {
        r.give_up(r.waiting_for());
        waiting = true;
      }
    }
    if (!waiting) throw std::logic_error(describe_stall());
  }
  core::Step oldest = std::min(leader_->step(), monitor_runner_->step());
  for (std::size_t i = 0; i < agent_runners_.size(); ++i) {
    const auto& r = *agent_runners_[i];
    if (slots_[i].crashed || !slots_[i].started || r.joining() || r.finished()) continue;
    oldest = std::min(oldest, r.step());
  }
  hub_.release_before(oldest);
}

void InProcessSwarm::run() { run_until(schedule_.steps); }

void InProcessSwarm::shuffle_poll_order(std::uint64_t seed) {
  shuffle_ = std::make_unique<core::Rng>(seed);
}

namespace {
// Forwards series rows to a progress callback.
class ProgressSink final : public monitor::StepSink {
 public:
  ProgressSink(std::function<void(const monitor::SeriesRow&, core::Step)> f, core::Step total)
      : f_(std::move(f)), total_(total) {}
  void on_step(const std::vector<protocol::Pose>& /*poses*/,
               const protocol::LeaderState& /*leader*/, const monitor::SeriesRow& row) override {
    if (f_) f_(row, total_);
  }

 private:
  std::function<void(const monitor::SeriesRow&, core::Step)> f_;
  core::Step total_;
};
}  // namespace

SimOutcome run_sim(const scenario::Scenario& s, const std::filesystem::path& dir,
                   const std::function<void(const monitor::SeriesRow&, core::Step)>& progress) {
  const auto start = std::chrono::steady_clock::now();
  monitor::ResultsWriter writer(dir, s);
  ProgressSink progress_sink(progress, s.total_steps());
  InProcessSwarm swarm(s, {&writer, &progress_sink});
  swarm.run();
  writer.write_map(swarm.monitor());
  writer.close();
  SimOutcome out;
  out.summary = swarm.monitor().summary();
  out.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  out.dir = dir;
  nlohmann::json metrics = monitor::metrics_json(s, out.summary);
  metrics["mode"] = "sim";
  const auto& gaps = swarm.monitor_runner().gaps();
  metrics["status"] = gaps.empty() ? "complete" : "incomplete";
  if (!gaps.empty()) metrics["incomplete_reason"] = monitor::describe_gaps(gaps);
  metrics["monitor_gaps"] = monitor::gaps_json(gaps);
  metrics["wall_seconds"] = out.wall_seconds;
  metrics["informed_replacements"] = swarm.leader().replacements();
  std::uint64_t clamps = 0;
  for (const auto& a : swarm.agents()) clamps += a->speed_clamps();
  metrics["speed_clamps"] = clamps;
  std::uint64_t not_waited = 0, member_poses = 0;
  for (const auto& r : swarm.agent_runners()) {
    not_waited += r->distant();
    member_poses += r->others();
  }
  metrics["poses_not_waited_for"] = not_waited;
  metrics["member_poses"] = member_poses;
  // Members an agent went on without and that stayed (AgentRunner::went_without), as
  // flockmap run reports them: each one makes the run differ from the lock-step one.
  nlohmann::json without = nlohmann::json::array();
  for (std::size_t i = 0; i < swarm.agent_runners().size(); ++i) {
    for (const auto& w : swarm.agent_runners()[i]->went_without()) {
      without.push_back(
          {{"agent", swarm.agents()[i]->id()}, {"without", w.agent}, {"step", w.step}});
    }
  }
  metrics["went_without"] = without;
  metrics["map_cells_by_agent"] = monitor::cells_by_agent(swarm.monitor().global_map());
  const auto& c = swarm.hub().counts();
  metrics["bus_samples"] = {{"pose", c.pose},
                            {"iterate", c.iterate},
                            {"iterate_cells", c.iterate_cells},
                            {"leader_command", c.leader_command},
                            {"role", c.role},
                            {"leader_state", c.leader_state},
                            {"measurement", c.measurement},
                            {"estimate", c.estimate}};
  writer.write_metrics(metrics);
  return out;
}

}  // namespace flockmap::sim
