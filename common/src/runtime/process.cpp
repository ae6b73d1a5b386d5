#include "flockmap/runtime/process.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <thread>

#include <fastdds/dds/log/Log.hpp>
#include <spdlog/cfg/env.h>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include "flockmap/scenario/schedule.hpp"

namespace flockmap::runtime {

namespace {

namespace flog = eprosima::fastdds::dds;

// Fast DDS's errors and its transports' warnings, into this process's log: the shared-memory
// transport, for one, says there when it finds a peer's port unhealthy and makes it anew,
// which is how a process can go deaf with no error of ours (Fast DDS's default consumer
// prints errors only, to stdout). Other warnings are left out: a 7-agent run makes about 650,
// nearly all expected ones (partitions that differ, by design of the tiles; QoS updates on a
// tile move; proxies unmatched at the end), as is the transport's "Buffer is being
// invalidated" (a full segment recycling its oldest buffer; reliability repairs). The first
// 20 of each category are logged.
class SpdlogConsumer : public flog::LogConsumer {
 public:
  void Consume(const flog::Log::Entry& e) override {
    const std::string category = e.context.category != nullptr ? e.context.category : "?";
    if (e.kind != flog::Log::Kind::Error &&
        (category.rfind("RTPS_TRANSPORT", 0) != 0 ||
         e.message.find("Buffer is being invalidated") != std::string::npos)) {
      return;
    }
    std::lock_guard<std::mutex> held(mutex_);
    const std::uint64_t seen = ++seen_[category];
    if (seen > kPerCategory) return;
    const auto level = e.kind == flog::Log::Kind::Error ? spdlog::level::err : spdlog::level::warn;
    spdlog::log(level, "Fast DDS [{}]: {}{}", category, e.message,
                seen == kPerCategory ? " (further ones of this category are not logged)" : "");
  }

 private:
  static constexpr std::uint64_t kPerCategory = 20;
  std::mutex mutex_;
  std::map<std::string, std::uint64_t> seen_;
};

std::atomic<bool> g_stop{false};
std::atomic<bool> g_report{false};
extern "C" void on_stop_signal(int /*sig*/) { g_stop.store(true); }
extern "C" void on_report_signal(int /*sig*/) { g_report.store(true); }
}  // namespace

void init_logging(const std::string& name) {
  // stderr: a monitor's stdout carries its progress lines to `flockmap run`.
  auto logger = spdlog::stderr_logger_mt(name);
  logger->set_pattern("%H:%M:%S.%e %n %l: %v");
  spdlog::set_default_logger(logger);
  spdlog::cfg::load_env_levels();  // SPDLOG_LEVEL=debug: discovery events and more
  flog::Log::ClearConsumers();
  flog::Log::RegisterConsumer(std::make_unique<SpdlogConsumer>());
  flog::Log::SetVerbosity(flog::Log::Kind::Warning);
}

ProcessContext make_context(const ScenarioOptions& so, const DdsCliOptions& dso) {
  ProcessContext c{resolve_scenario(so), {}, {}, {}};
  c.dds = to_dds_options(dso, c.scenario);
  c.loop.peer_timeout_seconds = peer_timeout_of(dso, c.scenario.agents.count);
  c.loop.startup_seconds = startup_timeout_of(dso, c.scenario.agents.count);
  c.loop.scenario_yaml = scenario::to_yaml(c.scenario);
  c.dds.scenario_hash = dds::scenario_hash(c.loop.scenario_yaml);
  c.limits = limits_of(c.scenario);
  return c;
}

dds::Limits limits_of(const scenario::Scenario& s) {
  const protocol::Schedule schedule = scenario::make_schedule(s);
  dds::Limits l;
  l.agents = schedule.capacity;  // ids of joining agents too
  l.members = s.agents.count;
  l.cells = s.make_grid().size();
  l.rounds = schedule.rounds;
  l.steps = schedule.steps;
  l.track_every = schedule.estimate_every;
  l.sense_every = schedule.sense_every;
  l.locality = scenario::make_locality(s);
  dds::set_physical_bounds(l, s.agents.sensing_range, s.consensus.c_v,
                           s.consensus.design == core::WeightDesign::ratio);
  return l;
}

const std::atomic<bool>& stop_requested() {
  static const bool installed = [] {
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
    struct sigaction report {};
    report.sa_handler = on_report_signal;
    sigemptyset(&report.sa_mask);
    report.sa_flags = SA_RESTART;
    sigaction(SIGUSR1, &report, nullptr);
    return true;
  }();
  (void)installed;
  return g_stop;
}

std::atomic<bool>& report_requested() {
  (void)stop_requested();  // installs the handlers
  return g_report;
}

void wait_until_gone(dds::DdsBus& bus, dds::Role role, double lease_seconds,
                     const std::atomic<bool>& stop) {
  const auto gone_by = std::chrono::steady_clock::now() +
                       std::chrono::duration<double>(3.0 * lease_seconds + 1.0);
  while (!stop && std::chrono::steady_clock::now() < gone_by) {
    {
      bus.receive();
      if (bus.gone(role)) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::this_thread::sleep_for(std::chrono::duration<double>(0.5 * lease_seconds + 0.5));
}

void write_stats(const std::string& path, dds::DdsBus& bus, const dds::LoopStats& stats,
                 dds::LoopResult result) {
  if (path.empty()) return;
  bus.receive();
  nlohmann::json j;
  j["participant"] = dds::participant_name(bus.role(), bus.id());
  j["result"] = dds::describe(result);
  if (result == dds::LoopResult::name_taken) j["name_taken"] = stats.refused;
  for (const auto& [topic, k] : bus.counters()) {
    j["topics"][topic] = {{"sent", k.sent},
                          {"received", k.received},
                          {"rejected", k.rejected},
                          {"bytes_sent", k.bytes_sent}};
  }
  j["duplicates"] = bus.duplicates();
  j["conflicts"] = bus.conflicts();
  j["filter_evaluations"] = bus.filter_evaluations();
  j["timeouts"] = stats.timeouts;
  j["participant_remade"] = bus.reopens();
  j["participant_wedged"] = bus.wedges();
  if (bus.role() == dds::Role::agent) {
    j["speed_clamps"] = stats.speed_clamps;
    j["poses_not_waited_for"] = stats.poses_not_waited_for;
    j["member_poses"] = stats.member_poses;
    nlohmann::json without = nlohmann::json::array();
    for (const auto& [agent, step] : stats.went_without)
      without.push_back({{"agent", agent}, {"step", step}});
    j["went_without"] = without;
    j["tile_moves"] = {{"writer", bus.tiles().writer_moves()},
                       {"reader", bus.tiles().reader_moves()}};
  }
  nlohmann::json lost = nlohmann::json::array();
  for (const auto& [agent, reason] : bus.losses())
    lost.push_back({{"agent", agent}, {"reason", reason}});
  j["lost_agents"] = lost;
  // CPU time of this process so far (every thread: the DDS ones do most of the work).
  rusage use{};
  if (getrusage(RUSAGE_SELF, &use) == 0) {
    auto seconds = [](const timeval& t) {
      return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec);
    };
    j["cpu_seconds"] = seconds(use.ru_utime) + seconds(use.ru_stime);
  }
  std::ofstream f(path);
  f << j.dump(2) << '\n';
  if (!f) spdlog::error("cannot write {}", path);
}

namespace {
// What the abort handler needs, set before it is installed (a handler may only write and exit).
std::atomic<int> g_done_status{-1};
char g_done_line[256];
std::size_t g_done_length = 0;

extern "C" void on_abort_after_work(int /*sig*/) {
  (void)!write(STDERR_FILENO, g_done_line, g_done_length);
  _exit(g_done_status.load());
}
}  // namespace

int work_done(int status, const std::string& who) {
  if (g_done_status.load() >= 0) return status;  // already recorded
  const int n = std::snprintf(g_done_line, sizeof g_done_line,
                              "%s: aborted inside Fast DDS after its work was done (a known "
                              "race of Fast DDS 2.9.1 when peers leave); exit status %d\n",
                              who.c_str(), status);
  g_done_length = n < 0 ? 0 : std::min(static_cast<std::size_t>(n), sizeof g_done_line - 1);
  g_done_status.store(status);
  struct sigaction sa {};
  sa.sa_handler = on_abort_after_work;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGABRT, &sa, nullptr);
  return status;
}

int exit_status(dds::LoopResult r, const std::string& who, const dds::LoopStats& stats) {
  if (r == dds::LoopResult::name_taken) {
    std::fprintf(stderr, "%s: %s\n", who.c_str(), stats.refused.c_str());
    spdlog::error("{}", stats.refused);
    return work_done(kExitIncomplete, who);
  }
  if (r == dds::LoopResult::refused) {
    std::fprintf(stderr, "%s: bad input: %s\n", who.c_str(), stats.refused.c_str());
    spdlog::error("{} refused to start: {}", who, stats.refused);
    return work_done(kExitBadInput, who);
  }
  return exit_status(r, who);
}

int exit_status(dds::LoopResult r, const std::string& who) {
  if (r == dds::LoopResult::finished) return work_done(kExitOk, who);
  spdlog::error("{} stopped: {}", who, dds::describe(r));
  return work_done(kExitIncomplete, who);
}

}  // namespace flockmap::runtime
