#pragma once

#include <functional>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "flockmap/dds/participant.hpp"
#include "flockmap/scenario/scenario.hpp"

namespace flockmap::runtime {

/// Exit statuses of every flockmap binary (SYSTEM.md).
inline constexpr int kExitOk = 0;          ///< the map was built (losses, if any, reported)
inline constexpr int kExitIncomplete = 1;  ///< the run could not complete
inline constexpr int kExitBadInput = 2;    ///< bad input; the reason is on stderr

/// The scenario options shared by every binary: --scenario, --agents, --seed, --weights,
/// --temporal (each binary adds the ones that apply).
struct ScenarioOptions {
  std::string scenario;  ///< empty: the built-in paper scenario
  std::optional<int> agents;
  std::string seed;  ///< empty: the scenario's; parsed by resolve_scenario
  std::string weights;
  std::string temporal;
};

void add_scenario_options(CLI::App& app, ScenarioOptions& o, bool with_overrides = true);

/// Loads the scenario and applies the overrides. Throws scenario::ScenarioError.
scenario::Scenario resolve_scenario(const ScenarioOptions& o);

/// The DDS options shared by every process: --profile, --peers, --server, --domain, --secure,
/// and the waits: --timeout (peer), --startup-timeout, --lease.
struct DdsCliOptions {
  std::string profile = "localhost";
  std::string peers;  ///< comma-separated
  std::string server;
  int domain = 0;
  double peer_timeout = 0.0;     ///< --timeout; 0: default_peer_timeout(agents)
  double startup_timeout = 0.0;  ///< --startup-timeout; 0: default_startup_timeout(agents)
  double lease = 0.0;  ///< 0: default_lease_seconds(agents)
  double heartbeat_ms = 0.0;  ///< --heartbeat; 0: default_heartbeat_ms(agents)
  /// --secure DIR: DDS Security with the certificate set in DIR (docs/SECURITY.md); empty:
  /// off. `flockmap run` also takes `auto` (a throwaway set in the run's folder).
  std::string secure;
};

void add_dds_options(CLI::App& app, DdsCliOptions& o);

/// The participant options for a swarm of `agents` agents (sizes ports and shared memory).
/// Throws scenario::ScenarioError naming the option if something is wrong.
dds::DdsOptions to_dds_options(const DdsCliOptions& o, const scenario::Scenario& s);

/// The participant lease unless --lease says otherwise: 4 s, and N/5 s for N > 20 agents. On
/// 2 cores 50 agent processes can starve one another's announcements for seconds (measured:
/// with 4 s, one or two false "lease expired" drops in most 50-agent runs on a busy machine);
/// a killed peer is noticed after it.
double default_lease_seconds(int agents);

/// The peer timeout and the start-up's unless --timeout and --startup-timeout say otherwise:
/// 30 s and 60 s up to 50 agents, and as (N/50)^2 times that above, as discovery grows: every
/// process of one computer discovers every other (N^2 participant pairs and their endpoint
/// matches). Measured on 2 cores: 50 agents start in about a minute; at 100 the leader's
/// step 0 came 3.4 minutes after the start, some agents' readers were matched with the
/// informed agents' writers later still, and with 30 s and 60 s agents stopped at step 0
/// ("the leader was lost") while every process ran. 100 agents: 120 s and 240 s.
double default_peer_timeout(int agents);
double default_startup_timeout(int agents);
/// --timeout and --startup-timeout as given, or their defaults for `agents`.
double peer_timeout_of(const DdsCliOptions& o, int agents);
double startup_timeout_of(const DdsCliOptions& o, int agents);

/// The heartbeat period unless --heartbeat says otherwise: 20 ms up to 10 agents, 100 ms
/// above. Each sample carries a heartbeat of its own, so the period only paces repairs and
/// the asking again of readers that answer late; on one machine with many more processes
/// than cores they all answer late (50 agents on 2 cores: 16 HEARTBEAT submessages per
/// DATA). Measured on 2 cores, 100 ms instead of 20 made a round 17 % faster at 20 agents
/// and 21 % at 50 (docs/LOCALITY.md). A lost sample that nothing follows waits up to the
/// period for its repair.
double default_heartbeat_ms(int agents);

/// The same options as command-line arguments, to pass on to a child process.
std::vector<std::string> dds_arguments(const DdsCliOptions& o);

/// The results folder to write: `out`, or results/NAME-MODE-TIMESTAMP when empty; created
/// here (with its parents). Throws scenario::ScenarioError on key --out if it cannot be.
std::string prepare_out_dir(const std::string& out, const scenario::Scenario& s, const char* mode);

/// Parses argv with CLI11 and runs `body`, mapping outcomes to exit statuses: --help 0, a
/// command-line or scenario error 2 (message on stderr, prefixed with the program name).
int run_main(CLI::App& app, int argc, char** argv, const std::function<int()>& body);

}  // namespace flockmap::runtime
