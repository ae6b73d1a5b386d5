#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "flockmap/agent/agent_node.hpp"
#include "flockmap/agent/agent_runner.hpp"
#include "flockmap/core/random.hpp"
#include "flockmap/leader/leader_runner.hpp"
#include "flockmap/monitor/monitor_node.hpp"
#include "flockmap/monitor/monitor_runner.hpp"
#include "flockmap/scenario/scenario.hpp"
#include "flockmap/sim/in_memory_bus.hpp"

namespace flockmap::sim {

/// A fault given to an in-process swarm, at a step of the agent concerned. Deterministic:
/// the same faults on the same scenario give the same bits.
struct Fault {
  enum class Kind {
    crash,      ///< the agent stops at `step` for good
    pause,      ///< the agent stops at `step` for `passes` passes of the swarm, then answers again
    join,       ///< the agent (an id from agents.count on, within agents.capacity) starts when
                ///< the swarm reaches `step`, asking to join
    cut,        ///< the link between the agent and `peer` carries nothing from the agent's `step`
                ///< on for `passes` passes (InMemoryHub::cut: the two suspect each other)
    cut_one_way,  ///< what the agent sends `peer` is lost from the agent's `step` on for
                  ///< `passes` passes; what `peer` sends arrives (InMemoryHub::cut_one_way:
                  ///< only `peer` suspects the agent)
    delay,      ///< the link between the agent and `peer` holds every sample `hold` passes, from
                ///< the agent's `step` on for `passes` passes (InMemoryHub::delay)
    partition,  ///< from the swarm's `step` on for `passes` passes the agents in `group` hear
                ///< only each other, and the other agents, the leader and the monitor only
                ///< each other (`agent` is not used). `group` must be a minority of the
                ///< agents: the leader and the monitor stay with the majority
    revoke,     ///< at its `step` the leader revokes the agent's informed role (if it holds it
                ///< then): it hands the role over (LeaderRunner::revoke)
  };
  Kind kind = Kind::crash;
  core::AgentId agent = 0;
  core::Step step = 0;
  int passes = 0;
  core::AgentId peer = -1;           ///< cut, cut_one_way, delay: the link's other end
  int hold = 0;                      ///< delay: passes a sample is held
  std::vector<core::AgentId> group;  ///< partition: one side
  /// join: where the agent starts (default: agent::start_position). A robot put down next
  /// to a flock that has moved on.
  std::optional<core::Vec2> at;
};

/// The whole swarm in one process: N agents, the leader and the monitor, each driven by its
/// own runner over an in-memory hub, exactly as the processes are driven over DDS.
class InProcessSwarm {
 public:
  /// @pre s has been validated (load_scenario / apply_overrides).
  explicit InProcessSwarm(const scenario::Scenario& s, std::vector<monitor::StepSink*> sinks = {});
  ~InProcessSwarm();

  /// Polls the runners in an order shuffled by `seed` on every pass instead of agents,
  /// leader, monitor. The results must not change: nothing may depend on delivery order.
  void shuffle_poll_order(std::uint64_t seed);

  /// Gives the swarm a fault (before run()). Throws std::invalid_argument for an agent that
  /// is not there (or, for a join, that is already there).
  void add_fault(const Fault& f);
  /// Which agents receive whose poses (default: scenario::make_locality; a plan that is not
  /// enabled: every agent every pose).
  /// @pre before run().
  void set_locality(const protocol::LocalityPlan& plan) { hub_.set_locality(plan); }
  /// Every agent's runner, and every joiner's, reports the poses it reads at its barriers.
  void observe_poses(const agent::AgentRunner::PoseObserver& f);
  /// The distance per step every agent's wait bound assumes (AgentRunner::set_wait_step_reach).
  void set_wait_step_reach(double d);
  /// Passes of the swarm before every endpoint suspects a stopped agent (default 20).
  void set_detect_passes(int passes) { hub_.set_detect_passes(passes); }

  /// Runs every step. Throws std::logic_error if no runner can progress (a protocol bug).
  void run();
  /// Runs until the monitor has completed `steps` steps (or the run ends); returns whether
  /// the run has ended.
  bool run_until(core::Step steps);
  /// Runs `passes` passes (or until the run ends); returns whether the run has ended.
  bool run_passes(long passes);

  const monitor::MonitorNode& monitor() const { return *monitor_node_; }
  const std::vector<std::unique_ptr<agent::AgentNode>>& agents() const { return agents_; }
  const std::vector<std::unique_ptr<agent::AgentRunner>>& agent_runners() const {
    return agent_runners_;
  }
  const monitor::MonitorRunner& monitor_runner() const { return *monitor_runner_; }
  const leader::LeaderRunner& leader() const { return *leader_; }
  leader::LeaderRunner& leader() { return *leader_; }
  const InMemoryHub& hub() const { return hub_; }
  InMemoryHub& hub() { return hub_; }
  const core::Grid& grid() const { return grid_; }
  core::Step steps() const { return schedule_.steps; }
  /// Passes of the swarm so far (each polls every runner once).
  long passes() const { return pass_; }

 private:
  bool all_finished() const;
  void one_pass();
  bool poll_agent(std::size_t i);
  core::Step swarm_step() const;
  void start_link_faults();
  void check_link_fault(const Fault& f) const;
  struct SlotState {
    std::vector<Fault> faults;
    bool crashed = false;
    bool started = true;
    long paused_until = -1;  ///< pass at which a pause ends (-1: not paused)
    std::size_t next_pause = 0;
  };
  std::vector<SlotState> slots_;
  std::vector<Fault> link_faults_;  ///< cut, delay, partition: not yet started
  long pass_ = 0;
  std::string describe_stall() const;

  scenario::Scenario scenario_;
  core::Grid grid_;
  std::shared_ptr<const std::vector<double>> truth_;
  protocol::Schedule schedule_;
  InMemoryHub hub_;
  std::vector<std::unique_ptr<agent::AgentNode>> agents_;
  std::vector<std::unique_ptr<agent::AgentRunner>> agent_runners_;
  std::unique_ptr<leader::LeaderRunner> leader_;
  std::unique_ptr<monitor::MonitorNode> monitor_node_;
  std::unique_ptr<monitor::MonitorRunner> monitor_runner_;
  std::unique_ptr<core::Rng> shuffle_;
  agent::AgentRunner::PoseObserver pose_observer_;
  double wait_step_reach_ = -1.0;
  void configure(agent::AgentRunner& r) const;
};

/// What `flockmap sim` reports.
struct SimOutcome {
  monitor::RunSummary summary;
  double wall_seconds = 0.0;
  std::filesystem::path dir;
};

/// Runs the reference swarm and writes the results folder `dir` (scenario.yaml, map.csv,
/// trajectories.csv, series.csv, metrics.json). `progress` (may be empty) is called with each
/// series row as the run goes.
SimOutcome run_sim(
    const scenario::Scenario& s, const std::filesystem::path& dir,
    const std::function<void(const monitor::SeriesRow&, core::Step total)>& progress);

}  // namespace flockmap::sim
