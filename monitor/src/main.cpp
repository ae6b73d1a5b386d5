// flockmap-monitor: assembles the global map from the agents' estimates over DDS, publishes
// it on flockmap/map, and writes the results folder.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <utility>

#include "flockmap/runtime/process.hpp"
#include "flockmap/dds/topics.hpp"
#include "flockmap/monitor/checkpoint.hpp"
#include "flockmap/monitor/journal.hpp"
#include "flockmap/monitor/live_view.hpp"
#include "flockmap/monitor/monitor_runner.hpp"
#include "flockmap/monitor/results.hpp"
#include "flockmap/ros2/publisher.hpp"
#include "flockmap/scenario/schedule.hpp"

namespace {

using namespace flockmap;

// The global map as flockmap/map carries it.
wire::GlobalMap global_map_sample(const monitor::MonitorNode& node,
                                  const protocol::Schedule& schedule,
                                  const monitor::SeriesRow& row) {
  const auto& g = node.grid();
  const auto& map = node.global_map();
  wire::GlobalMap m;
  m.version(wire::PROTOCOL_VERSION);
  m.step(row.step);
  m.steps(schedule.steps);
  m.x_min(g.x_min());
  m.y_min(g.y_min());
  m.spacing(g.spacing());
  m.nx(g.nx());
  m.ny(g.ny());
  m.estimate(map.estimate);
  m.confidence(map.confidence);
  m.coverage(row.coverage);
  m.rmse(row.rmse);
  return m;
}

// Publishes the global map whenever the agents' fused maps come in, and at the last step.
class MapPublisher final : public monitor::StepSink {
 public:
  MapPublisher(const monitor::MonitorNode& node, flockmap::dds::DdsBus& bus,
               const protocol::Schedule& sch)
      : node_(node), bus_(bus), schedule_(sch) {}
  void on_step(const std::vector<protocol::Pose>& /*poses*/, const protocol::LeaderState& /*l*/,
               const monitor::SeriesRow& row) override {
    if (!schedule_.publishes_estimate(row.step)) return;
    bus_.publish_map(global_map_sample(node_, schedule_, row));
  }

 private:
  const monitor::MonitorNode& node_;
  flockmap::dds::DdsBus& bus_;
  protocol::Schedule schedule_;
};

// --ros2: the same maps as ROS 2 messages (ros2/README.md), and every step's poses.
class Ros2Sink final : public monitor::StepSink {
 public:
  Ros2Sink(const monitor::MonitorNode& node, ros2::Publisher& out, const protocol::Schedule& sch)
      : node_(node), out_(out), schedule_(sch) {}
  void on_step(const std::vector<protocol::Pose>& poses, const protocol::LeaderState& /*l*/,
               const monitor::SeriesRow& row) override {
    std::vector<ros2::AgentPose> a;
    a.reserve(poses.size());
    for (const auto& p : poses) a.push_back({p.q.x(), p.q.y(), p.p.x(), p.p.y()});
    out_.publish_poses(row.step, a);
    if (schedule_.publishes_estimate(row.step)) {
      out_.publish_map(global_map_sample(node_, schedule_, row));
    }
  }

 private:
  const monitor::MonitorNode& node_;
  ros2::Publisher& out_;
  protocol::Schedule schedule_;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"flockmap-monitor: the global map of a flockmap swarm", "flockmap-monitor"};
  runtime::ScenarioOptions so;
  runtime::add_scenario_options(app, so);
  runtime::DdsCliOptions dso;
  runtime::add_dds_options(app, dso);
  std::string out;
  app.add_option("--out", out, "results folder (default: results/NAME-run-TIMESTAMP)");
  bool resume = false;
  app.add_flag("--resume", resume,
               "take up a run whose monitor was lost, from the checkpoint in --out (the same "
               "folder); the swarm's histories hold what came after it");
  std::string http;
  app.add_option("--http", http, "serve the live view (page, /events, /snapshot) at ADDR:PORT")
      ->check(CLI::Validator(
          [](std::string& v) {
            try {
              monitor::parse_http_endpoint(v);
              return std::string();
            } catch (const std::invalid_argument& e) {
              return std::string(e.what());
            }
          },
          "ADDR:PORT"));
  std::string http_token_file;
  app.add_option("--http-token-file", http_token_file,
                 "the live view answers only requests with the token in FILE (its first line), "
                 "as ?token=T or 'Authorization: Bearer T' (or set FLOCKMAP_HTTP_TOKEN)");

  bool ros2 = false;
  app.add_flag("--ros2", ros2,
               "also publish the map and the poses as ROS 2 topics (/flockmap/map "
               "nav_msgs/OccupancyGrid, /flockmap/grid_map grid_map_msgs/GridMap, "
               "/flockmap/poses geometry_msgs/PoseArray; ros2/README.md)");

  return runtime::run_main(app, argc, argv, [&]() -> int {
    runtime::init_logging("flockmap-monitor");
    if (ros2 && !dso.secure.empty()) {
      throw scenario::ScenarioError("command line", "--ros2",
                                    "cannot be combined with --secure: the ROS 2 topics would "
                                    "need a certificate and permissions of their own (SROS 2)");
    }
    if (resume && out.empty()) {
      throw scenario::ScenarioError("command line", "--resume",
                                    "needs --out: the results folder of the run to take up");
    }
    const runtime::ProcessContext c = runtime::make_context(so, dso);
    const auto& s = c.scenario;
    const std::string dir = resume ? out : runtime::prepare_out_dir(out, s, "run");
    const auto& stop = runtime::stop_requested();
    const protocol::Schedule schedule = scenario::make_schedule(s);
    const core::Grid grid = s.make_grid();
    monitor::MonitorNode node(grid, grid.sample(*s.make_field()), s.agents.comm_range);
    monitor::Checkpoint resumed;
    if (resume) {
      try {
        resumed = monitor::read_checkpoint(dir, grid, schedule.capacity);
      } catch (const std::runtime_error& e) {
        throw scenario::ScenarioError("command line", "--resume", e.what());
      }
      node.restore(resumed.node);
    }
    std::unique_ptr<monitor::LiveView> live;  // listening before DDS starts, up until we return
    if (!http_token_file.empty() && http.empty()) {
      throw scenario::ScenarioError("command line", "--http-token-file", "needs --http");
    }
    if (!http.empty()) {
      monitor::LiveView::Options live_options;
      try {
        live_options.token = monitor::read_http_token(http_token_file);
      } catch (const std::invalid_argument& e) {
        throw scenario::ScenarioError("command line", "--http-token-file", e.what());
      }
      try {
        live = std::make_unique<monitor::LiveView>(
            node, s, schedule, monitor::parse_http_endpoint(http), std::move(live_options));
      } catch (const monitor::ListenError& e) {
        throw scenario::ScenarioError("command line", "--http", e.what());
      }
    }
    auto writer = resume ? monitor::ResultsWriter(dir, resumed.files) : monitor::ResultsWriter(dir, s);
    flockmap::dds::DdsBus bus(c.dds, flockmap::dds::Role::monitor, 0, c.limits);
    MapPublisher publisher(node, bus, schedule);
    std::unique_ptr<ros2::Publisher> ros2_out;
    std::unique_ptr<Ros2Sink> ros2_sink;
    if (ros2) {
      ros2_out = std::make_unique<ros2::Publisher>(c.dds, s.dt);
      ros2_sink = std::make_unique<Ros2Sink>(node, *ros2_out, schedule);
    }
    monitor::Journal journal(schedule.steps);
    journal.restore(resumed.informed_changes);
    // The checkpoint before the map goes out: the leader paces the swarm from the published
    // map's step, so the swarm's histories always reach back to the checkpoint's.
    std::vector<monitor::StepSink*> sinks = {&writer, &journal};
    if (live) sinks.push_back(live.get());
    monitor::MonitorRunner runner(node, bus, schedule, {});
    monitor::Checkpointer checkpointer(node, runner, writer, journal, schedule, resumed);
    sinks.push_back(&checkpointer);
    sinks.push_back(&publisher);
    if (ros2_sink) sinks.push_back(ros2_sink.get());
    runner.set_sinks(sinks);
    if (resume) {
      // The lost monitor's name stays bound to it until its lease runs out (the leader would
      // refuse our maps until then): wait until we see it go too, then half a lease more.
      runtime::wait_until_gone(bus, flockmap::dds::Role::monitor, c.dds.lease_seconds, stop);
      runner.resume(resumed.step + 1, resumed.membership, resumed.late, resumed.gaps);
      spdlog::info("resuming at step {} from the checkpoint in {}", resumed.step + 1, dir);
    }
    flockmap::dds::LoopOptions loop = c.loop;
    loop.needs_monitor = false;
    loop.give_up = [&runner](const std::vector<core::AgentId>& agents) { runner.give_up(agents); };
    flockmap::dds::LoopStats stats;
    const auto result = flockmap::dds::run_endpoint(runner, bus, s.agents.count, loop, stop, stats);
    writer.close();
    if (result == flockmap::dds::LoopResult::refused || runner.step() == 0) {
      // It never took part, or nothing was mapped: there is nothing to write.
      return runtime::exit_status(result, "flockmap-monitor", stats);
    }
    // Whatever happened, what the swarm had mapped is written; a run that did not reach its
    // last step says so (status, incomplete_reason, steps_completed).
    const bool finished = result == flockmap::dds::LoopResult::finished;
    const bool with_gaps = finished && !runner.gaps().empty();
    const bool complete = finished && !with_gaps;
    writer.write_map(node);
    nlohmann::json m = monitor::metrics_json(s, node.summary());
    m["mode"] = "run";
    m["status"] = complete ? "complete" : "incomplete";
    m["steps_completed"] = runner.step();
    m["monitor_gaps"] = monitor::gaps_json(runner.gaps());
    if (with_gaps) {
      m["incomplete_reason"] = monitor::describe_gaps(runner.gaps());
      spdlog::error("{}", m["incomplete_reason"].get<std::string>());
    } else if (!complete) {
      // A resumed monitor that got nowhere found the swarm gone: it had finished (a monitor
      // lost in its last steps) or was lost itself meanwhile.
      const bool found_nobody = resume && runner.step() == resumed.step + 1 &&
                                result != flockmap::dds::LoopResult::interrupted;
      m["incomplete_reason"] =
          found_nobody ? "this monitor took up the run at step " + std::to_string(runner.step()) +
                             " but the swarm had finished or gone; the results are what its "
                             "checkpoint held"
                       : result == flockmap::dds::LoopResult::name_taken
                           ? stats.refused
                           : std::string(flockmap::dds::describe(result));
      if (found_nobody) spdlog::error("{}", m["incomplete_reason"].get<std::string>());
    }
    m["wall_seconds"] = checkpointer.wall_seconds();
    m["monitor_resumed_at"] = checkpointer.resumed_at();
    bus.receive();
    // Losses and joins as the swarm agreed on them, with the reasons this process saw.
    std::map<core::AgentId, std::string> reasons;
    for (const auto& [agent, reason] : bus.losses()) reasons[agent] = reason;
    m.update(monitor::membership_json(runner.membership().history(), schedule, reasons));
    m["membership_late_changes"] = runner.late();
    m["map_cells_by_agent"] = monitor::cells_by_agent(node.global_map());
    m["informed_changes"] = monitor::informed_json(journal.informed_changes());
    nlohmann::json topics = nlohmann::json::object();
    std::uint64_t rejected = 0;
    for (const auto& [topic, k] : bus.counters()) {
      topics[topic] = {{"sent", k.sent},
                       {"received", k.received},
                       {"rejected", k.rejected},
                       {"bytes_sent", k.bytes_sent}};
      rejected += k.rejected;
    }
    m["dds_topics"] = topics;
    m["dds_rejected"] = rejected;
    m["dds_duplicates"] = bus.duplicates();
    m["dds_conflicts"] = bus.conflicts();
    m["dds_timeouts"] = stats.timeouts;
    m["dds_profile"] = c.dds.profile;
    m["dds_domain"] = c.dds.domain;
    if (ros2_out) {
      m["ros2_sent"] = {{"maps", ros2_out->maps_sent()}, {"poses", ros2_out->poses_sent()}};
    }
    writer.write_metrics(m);
    if (with_gaps) return runtime::work_done(runtime::kExitIncomplete, "flockmap-monitor");
    if (!complete) return runtime::exit_status(result, "flockmap-monitor");
    std::error_code ignored;  // the run is complete: nothing to resume
    std::filesystem::remove(std::filesystem::path(dir) / "checkpoint.json", ignored);
    std::printf("done dir=%s\n", dir.c_str());
    std::fflush(stdout);
    return runtime::work_done(runtime::kExitOk, "flockmap-monitor");
  });
}
