// flockmap-leader: the virtual leader, as its own process over DDS.
#include <spdlog/spdlog.h>
#include <algorithm>
#include <chrono>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "flockmap/runtime/process.hpp"
#include "flockmap/dds/topics.hpp"
#include "flockmap/leader/leader_runner.hpp"
#include "flockmap/scenario/schedule.hpp"

int main(int argc, char** argv) {
  using namespace flockmap;
  CLI::App app{"flockmap-leader: the virtual leader of a flockmap swarm", "flockmap-leader"};
  runtime::ScenarioOptions so;
  runtime::add_scenario_options(app, so);
  runtime::DdsCliOptions dso;
  runtime::add_dds_options(app, dso);
  bool resume = false;
  app.add_flag("--resume", resume,
               "take over a running swarm whose leader was lost: from the step after the "
               "monitor's latest map, with the informed agents the agents' poses report");
  std::string stats_file;
  app.add_option("--stats", stats_file, "write this process's DDS counters (JSON) here at the end");

  return runtime::run_main(app, argc, argv, [&]() -> int {
    runtime::init_logging("flockmap-leader");
    const runtime::ProcessContext c = runtime::make_context(so, dso);
    const auto& s = c.scenario;
    const auto& stop = runtime::stop_requested();
    flockmap::dds::DdsBus bus(c.dds, flockmap::dds::Role::leader, 0, c.limits);
    const protocol::Schedule schedule = scenario::make_schedule(s);
    // It sees the agents' poses in tracks (up to track_every steps late): its commands go
    // that far ahead and more.
    leader::LeaderRunner runner(bus, s.make_path(), schedule, s.dt,
                                flockmap::dds::leader_lookahead(c.limits));
    // The monitor publishes its map every estimate_every steps; keep the swarm within
    // monitor_lag() steps of it, so that it never falls out of a topic's history (a restarted
    // monitor reads there what came after its checkpoint). A monitor that is gone is waited
    // for a peer timeout's time (flockmap run restarts it); then the swarm goes on without
    // it: the swarm never waits on the monitor for good.
    const int lag = flockmap::dds::monitor_lag(c.limits);
    std::optional<std::chrono::steady_clock::time_point> monitor_gone_since;
    runner.set_gate([&](core::Step t) {
      if (t <= bus.monitor_step() + lag - schedule.estimate_every) return true;
      if (!bus.gone(flockmap::dds::Role::monitor)) {
        monitor_gone_since.reset();
        return false;
      }
      const auto now = std::chrono::steady_clock::now();
      if (!monitor_gone_since) {
        monitor_gone_since = now;
        spdlog::warn("step {}: the monitor is gone; the swarm waits {} s for it to come back",
                     t, c.loop.peer_timeout_seconds);
      }
      return now - *monitor_gone_since >
             std::chrono::duration<double>(c.loop.peer_timeout_seconds);
    });
    if (resume) {
      runtime::wait_until_gone(bus, flockmap::dds::Role::leader, c.dds.lease_seconds, stop);
      // Wait (bounded) for the monitor's map and every agent's latest pose (pose tracks are
      // transient-local), then take over where the monitor needs the leader's states from.
      const auto deadline = std::chrono::steady_clock::now() +
                            std::chrono::duration<double>(c.loop.startup_seconds);
      core::Step from = -1;
      std::vector<core::AgentId> informed;
      std::vector<protocol::Handover> handovers;  // the lost leader's, as the tracks carry them
      while (!stop && std::chrono::steady_clock::now() < deadline) {
        {
          bus.receive();
          bool all = true;
          informed.clear();
          handovers.clear();
          for (core::AgentId a = 0; a < s.agents.count; ++a) {
            const protocol::Pose* p = bus.latest_pose(a);
            if (p == nullptr) {
              all = false;
              continue;
            }
            if (p->informed) informed.push_back(a);
            handovers.insert(handovers.end(), p->handovers.begin(), p->handovers.end());
          }
          std::sort(handovers.begin(), handovers.end());
          handovers.erase(std::unique(handovers.begin(), handovers.end()), handovers.end());
          if (all && bus.monitor_step() >= 0) {
            from = bus.monitor_step() + 1;
            break;
          }
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      if (from < 0) {
        std::string missing;
        for (core::AgentId a = 0; a < s.agents.count; ++a) {
          if (bus.latest_pose(a) == nullptr) missing += (missing.empty() ? "" : ",") + std::to_string(a);
        }
        spdlog::error("--resume: the swarm's state did not come within {} s (no pose of agents "
                      "[{}]; the monitor's latest map: step {})",
                      c.loop.startup_seconds, missing, bus.monitor_step());
        return runtime::work_done(runtime::kExitIncomplete, "flockmap-leader");
      }
      std::string ids;
      for (core::AgentId a : informed) ids += (ids.empty() ? "" : ",") + std::to_string(a);
      spdlog::info("resuming at step {} with informed agents {}", from, ids);
      runner.resume(from, informed, handovers);
    }
    flockmap::dds::LoopStats stats;
    std::vector<core::AgentId> informed;
    auto log_informed = [&] {
      if (runner.informed() == informed) return;
      informed = runner.informed();
      std::string ids;
      for (core::AgentId a : informed) ids += (ids.empty() ? "" : ",") + std::to_string(a);
      spdlog::info("step {}: informed agents {}", runner.step() - 1, ids);
    };
    const auto result =
        flockmap::dds::run_endpoint(runner, bus, s.agents.count, c.loop, stop, stats, log_informed);
    runtime::write_stats(stats_file, bus, stats, result);
    return runtime::exit_status(result, "flockmap-leader", stats);
  });
}
