// flockmap-agent: one sensor of a swarm, as its own process over DDS.
#include <cstdio>
#include <cmath>
#include <vector>
#include <memory>

#include <spdlog/spdlog.h>

#include "flockmap/agent/agent_runner.hpp"
#include "flockmap/agent/factory.hpp"
#include "flockmap/runtime/process.hpp"
#include "flockmap/scenario/schedule.hpp"

int main(int argc, char** argv) {
  using namespace flockmap;
  CLI::App app{"flockmap-agent: one sensor of a flockmap swarm", "flockmap-agent"};
  int id = -1;
  app.add_option("--id", id, "this agent's id, 0 .. agents-1")->required();
  runtime::ScenarioOptions so;
  runtime::add_scenario_options(app, so);
  runtime::DdsCliOptions dso;
  runtime::add_dds_options(app, dso);
  bool join = false;
  app.add_flag("--join", join,
               "join a running swarm: admitted at a step the swarm agrees on (an id from "
               "agents.count on needs agents.capacity above count)");
  std::vector<double> at;
  app.add_option("--at", at, "start here (X Y) instead of the scenario's start position")
      ->expected(2)
      ->delimiter(',');
  std::string stats_file;
  app.add_option("--stats", stats_file, "write this process's DDS counters (JSON) here at the end");

  return runtime::run_main(app, argc, argv, [&]() -> int {
    runtime::init_logging(flockmap::dds::participant_name(flockmap::dds::Role::agent, id));
    const runtime::ProcessContext c = runtime::make_context(so, dso);
    const auto& s = c.scenario;
    const protocol::Schedule schedule = scenario::make_schedule(s);
    if (id < 0 || id >= schedule.capacity) {
      throw scenario::ScenarioError(
          "command line", "--id",
          std::to_string(id) + " is not an agent of this scenario (ids 0.." +
              std::to_string(schedule.capacity - 1) + "; agents.capacity makes room for more)");
    }
    if (id >= s.agents.count && !join) {
      throw scenario::ScenarioError("command line", "--id",
                                    std::to_string(id) + " is beyond agents.count = " +
                                        std::to_string(s.agents.count) +
                                        ": such an agent can only --join a running swarm");
    }
    const auto& stop = runtime::stop_requested();
    const core::Grid grid = s.make_grid();
    auto truth = std::make_shared<const std::vector<double>>(grid.sample(*s.make_field()));
    core::Vec2 start = agent::start_position(s, id);
    if (!at.empty()) {
      if (!std::isfinite(at[0]) || !std::isfinite(at[1])) {
        throw scenario::ScenarioError("command line", "--at", "the position must be finite");
      }
      start = {at[0], at[1]};
    }
    auto node = agent::make_simulated_agent(s, id, start, grid, truth);
    flockmap::dds::DdsBus bus(c.dds, flockmap::dds::Role::agent, id, c.limits);
    bus.place(start);  // where its first pose will be (a joiner's too: it has not moved yet)
    agent::AgentRunner runner(*node, bus, schedule, join);
    flockmap::dds::LoopStats stats;
    flockmap::dds::LoopOptions loop = c.loop;
    loop.joining = join;
    loop.needs_monitor = false;  // the swarm never waits for the monitor
    loop.give_up = [&runner](const std::vector<core::AgentId>& agents) { runner.give_up(agents); };
    loop.report = &runtime::report_requested();
    loop.describe = [&runner] {
      std::string ids;
      for (core::AgentId a : runner.waiting_for()) ids += " " + std::to_string(a);
      std::string members;
      for (core::AgentId a : runner.members()) members += " " + std::to_string(a);
      return "step " + std::to_string(runner.step()) + ", " + agent::to_string(runner.phase()) +
             ", round " + std::to_string(runner.round()) + ", waiting for [" + ids +
             " ], members [" + members + " ], changes [" + [&runner] {
               std::string text;
               for (const auto& v : runner.membership().history())
                 text += " " + std::string(v.join ? "+" : "-") + std::to_string(v.agent) + "@" +
                      std::to_string(v.effective);
               return text;
             }() + " ], late " + std::to_string(runner.membership().late()) + ", conflicts " +
             std::to_string(runner.membership().conflicts());
    };
    // Say when this agent leaves the swarm (dropped while it did not answer) and joins it.
    bool out = join;
    int joins = 0;
    bool clamp_said = false;
    auto log_membership = [&] {
      if (runner.joining() && !out) {
        spdlog::warn("step {}: the swarm dropped this agent; asking to join again",
                     runner.step());
      }
      if (runner.joins() != joins) {
        joins = runner.joins();
        spdlog::info("step {}: joined the swarm", runner.step());
      }
      out = runner.joining();
      if (node->speed_clamps() > 0 && !clamp_said) {
        clamp_said = true;
        spdlog::warn("step {}: this agent's speed was clamped to agents.max_speed = {} (further "
                     "clamps are counted: speed_clamps in its stats and in metrics.json)",
                     runner.step(), s.agents.max_speed);
      }
    };
    const auto result = flockmap::dds::run_endpoint(runner, bus, s.agents.count, loop, stop, stats,
                                                    log_membership);
    stats.speed_clamps = node->speed_clamps();
    stats.poses_not_waited_for = runner.distant();
    stats.member_poses = runner.others();
    for (const auto& w : runner.went_without()) stats.went_without.emplace_back(w.agent, w.step);
    runtime::write_stats(stats_file, bus, stats, result);
    return runtime::exit_status(result, flockmap::dds::participant_name(flockmap::dds::Role::agent, id), stats);
  });
}
