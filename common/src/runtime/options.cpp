#include "flockmap/runtime/options.hpp"

#include <algorithm>
#include <charconv>
#include <cstdlib>
#include <ctime>
#include <exception>
#include <filesystem>
#include <iostream>
#include <system_error>

#include <spdlog/spdlog.h>

#include "flockmap/dds/dds_bus.hpp"

namespace flockmap::runtime {

void add_scenario_options(CLI::App& app, ScenarioOptions& o, bool with_overrides) {
  app.add_option("--scenario", o.scenario,
                 "scenario file (YAML); default: the built-in paper scenario");
  if (!with_overrides) return;
  app.add_option("--agents", o.agents, "number of agents (overrides agents.count)")
      ->check(CLI::Range(1, 100000));
  app.add_option("--seed", o.seed, "master random seed, 0 to 2^64-1 (overrides seed)");
  app.add_option("--weights", o.weights, "consensus weights: ratio, wd1 or wd2")
      ->check(CLI::IsMember({"ratio", "wd1", "wd2"}));
  app.add_option("--temporal", o.temporal, "temporal fusion: weighted or average")
      ->check(CLI::IsMember({"weighted", "average"}));
}

scenario::Scenario resolve_scenario(const ScenarioOptions& o) {
  scenario::Scenario s =
      o.scenario.empty() ? scenario::builtin_paper_scenario() : scenario::load_scenario(o.scenario);
  scenario::Overrides ov;
  ov.agents = o.agents;
  if (!o.seed.empty()) {
    std::uint64_t seed = 0;
    const char* end = o.seed.data() + o.seed.size();
    const auto [ptr, ec] = std::from_chars(o.seed.data(), end, seed);
    if (ec != std::errc() || ptr != end) {
      throw scenario::ScenarioError(
          "command line", "--seed",
          "expected a whole number from 0 to 2^64-1, got '" + o.seed + "'");
    }
    ov.seed = seed;
  }
  if (!o.weights.empty()) {
    core::WeightDesign w;
    if (!core::parse_weight_design(o.weights, w)) {
      throw scenario::ScenarioError("command line", "--weights", "expected ratio, wd1 or wd2");
    }
    ov.weights = w;
  }
  if (!o.temporal.empty()) {
    core::TemporalMode t;
    if (!core::parse_temporal_mode(o.temporal, t)) {
      throw scenario::ScenarioError("command line", "--temporal", "expected weighted or average");
    }
    ov.temporal = t;
  }
  scenario::apply_overrides(s, ov);
  return s;
}

std::string prepare_out_dir(const std::string& out, const scenario::Scenario& s, const char* mode) {
  std::string dir = out;
  if (dir.empty()) {
    const std::time_t now = std::time(nullptr);
    std::tm tm{};
    localtime_r(&now, &tm);
    char stamp[32];
    std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &tm);
    dir = "results/" + s.name + "-" + mode + "-" + stamp;
  }
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw scenario::ScenarioError("command line", "--out", dir + ": " + ec.message());
  return dir;
}

void add_dds_options(CLI::App& app, DdsCliOptions& o) {
  app.add_option("--profile", o.profile,
                 "DDS profile: localhost (default), peers, server, or a Fast DDS XML file");
  app.add_option("--peers", o.peers, "with --profile peers: HOST[,HOST...] (IPv4)");
  app.add_option("--server", o.server, "with --profile server: discovery server HOST:PORT");
  app.add_option("--domain", o.domain, "DDS domain id (0-232)")->check(CLI::Range(0, 232));
  app.add_option("--secure", o.secure,
                 "DDS Security with the certificates in DIR (scripts/make-certs.sh); flockmap "
                 "run also takes auto: a throwaway set for this run");
  app.add_option("--timeout", o.peer_timeout,
                 "seconds a peer we wait for may stay silent before it is dropped; default 30, "
                 "30 (N/50)^2 for N > 50 agents")
      ->check(CLI::Range(0.1, 86400.0));
  app.add_option("--startup-timeout", o.startup_timeout,
                 "seconds to wait for the whole swarm to appear; default 60, 60 (N/50)^2 for "
                 "N > 50 agents")
      ->check(CLI::Range(0.1, 86400.0));
  app.add_option("--lease", o.lease,
                 "DDS participant lease in seconds (a dead peer is noticed after it); default 4, "
                 "N/5 for N > 20 agents, 10 (N/50)^2 for N > 50")
      ->check(CLI::Range(0.5, 3600.0));
  app.add_option("--heartbeat", o.heartbeat_ms,
                 "milliseconds between a reliable writer's heartbeats to a reader that has not "
                 "acknowledged (the longest a lost sample waits for its repair); default 20, "
                 "100 for N > 10 agents")
      ->check(CLI::Range(1.0, 10000.0));
}

namespace {
double discovery_scale(int agents) {
  const double n = std::max(1.0, agents / 50.0);
  return n * n;
}
}  // namespace

// The lease: 4 s, N/5 above 20 agents; above 50 it grows as discovery does, (N/50)^2: 40 s
// at 100. With 20 s there, a live agent went unheard for a whole lease 1 to 2 minutes into
// the start in 3 of 4 runs (2 to 17 leases run out, while every process opens every other's
// shared-memory port), and in 6 of the 15 pairs with such a drop the two agents exchanged
// none of the samples they waited for until a timeout (docs/LOCALITY.md, "100 agent
// processes, 300 steps"); with 40 s, none ran out at start-up in either of two runs.
double default_lease_seconds(int agents) {
  return std::max(4.0, std::min(agents, 50) / 5.0 * discovery_scale(agents));
}

double default_peer_timeout(int agents) { return 30.0 * discovery_scale(agents); }
double default_startup_timeout(int agents) { return 60.0 * discovery_scale(agents); }
double peer_timeout_of(const DdsCliOptions& o, int agents) {
  return o.peer_timeout > 0.0 ? o.peer_timeout : default_peer_timeout(agents);
}
double startup_timeout_of(const DdsCliOptions& o, int agents) {
  return o.startup_timeout > 0.0 ? o.startup_timeout : default_startup_timeout(agents);
}

double default_heartbeat_ms(int agents) { return agents > 10 ? 100.0 : 20.0; }

dds::DdsOptions to_dds_options(const DdsCliOptions& o, const scenario::Scenario& s) {
  dds::DdsOptions d;
  d.profile = o.profile;
  d.server = o.server;
  d.domain = o.domain;
  d.lease_seconds = o.lease > 0.0 ? o.lease : default_lease_seconds(s.agents.count);
  d.heartbeat_seconds =
      (o.heartbeat_ms > 0.0 ? o.heartbeat_ms : default_heartbeat_ms(s.agents.count)) / 1000.0;
  std::string rest = o.peers;
  while (!rest.empty()) {
    const auto comma = rest.find(',');
    d.peers.push_back(rest.substr(0, comma));
    rest = comma == std::string::npos ? "" : rest.substr(comma + 1);
  }
  d.participants = s.agents.count + 3;
  d.network_wait_seconds = startup_timeout_of(o, s.agents.count);
  // Room in each shared-memory segment for a round of every agent's iterates.
  const double bytes = 2.0 * s.agents.count * s.make_grid().size() * 32.0;
  d.shm_segment_size = static_cast<std::uint32_t>(std::min(64.0e6, std::max(2.0e6, bytes)));
  if (o.secure == "auto") {
    throw scenario::ScenarioError("command line", "--secure",
                                  "auto is for flockmap run only; give the folder of a "
                                  "certificate set (scripts/make-certs.sh)");
  }
  if (!o.secure.empty()) {
    std::error_code ec;
    if (!std::filesystem::is_directory(o.secure, ec)) {
      throw scenario::ScenarioError("command line", "--secure",
                                    "'" + o.secure + "' is not a folder of certificates");
    }
    d.secure = std::filesystem::absolute(o.secure).string();
  }
  const bool named = d.profile == "localhost" || d.profile == "peers" || d.profile == "server";
  if (!named && !std::filesystem::is_regular_file(d.profile)) {
    throw scenario::ScenarioError("command line", "--profile",
                                  "'" + d.profile +
                                      "' is neither localhost, peers, server nor a readable "
                                      "Fast DDS XML file");
  }
  if (const std::string why = dds::validate(d); !why.empty()) {
    const std::string key = why.rfind("--", 0) == 0 ? why.substr(0, why.find(' ')) : "--profile";
    throw scenario::ScenarioError("command line", key, why);
  }
  return d;
}

std::vector<std::string> dds_arguments(const DdsCliOptions& o) {
  std::vector<std::string> a = {"--profile", o.profile, "--domain", std::to_string(o.domain)};
  if (o.peer_timeout > 0.0) a.insert(a.end(), {"--timeout", std::to_string(o.peer_timeout)});
  if (o.startup_timeout > 0.0) {
    a.insert(a.end(), {"--startup-timeout", std::to_string(o.startup_timeout)});
  }
  if (o.lease > 0.0) a.insert(a.end(), {"--lease", std::to_string(o.lease)});
  if (o.heartbeat_ms > 0.0) a.insert(a.end(), {"--heartbeat", std::to_string(o.heartbeat_ms)});
  if (!o.peers.empty()) a.insert(a.end(), {"--peers", o.peers});
  if (!o.server.empty()) a.insert(a.end(), {"--server", o.server});
  if (!o.secure.empty()) a.insert(a.end(), {"--secure", o.secure});
  return a;
}

int run_main(CLI::App& app, int argc, char** argv, const std::function<int()>& body) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << app.get_name() << ": " << e.what() << "\n";
    return kExitBadInput;
  }
  try {
    const int code = body();
    if (dds::abandoned_participants() > 0) {
      // A participant left wedged in a Fast DDS deadlock (DdsBus::abandon) is still there:
      // Fast DDS's static destructors would wait for it for ever. Everything of ours is
      // written and closed by now.
      spdlog::warn("ending without Fast DDS's clean-up: a participant of this process is wedged");
      spdlog::shutdown();
      std::cout.flush();
      std::cerr.flush();
      std::_Exit(code);
    }
    return code;
  } catch (const scenario::ScenarioError& e) {
    std::cerr << app.get_name() << ": bad input: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << app.get_name() << ": error: " << e.what() << "\n";
    return kExitIncomplete;
  }
}

}  // namespace flockmap::runtime
