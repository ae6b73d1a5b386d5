#pragma once

#include <atomic>
#include <string>

#include "flockmap/runtime/options.hpp"
#include "flockmap/dds/endpoint_loop.hpp"
#include "flockmap/scenario/scenario.hpp"

namespace flockmap::runtime {

/// What every swarm process (agent, leader, monitor) derives from its command line.
struct ProcessContext {
  scenario::Scenario scenario;
  dds::DdsOptions dds;
  dds::LoopOptions loop;
  dds::Limits limits;
};

/// What a receiver of this scenario's swarm accepts (ids, steps, sizes, physical bounds).
dds::Limits limits_of(const scenario::Scenario& s);

/// Logs of this process go to stderr, named `name` (for instance flockmap-agent-3).
void init_logging(const std::string& name);

/// Resolves the scenario and the DDS options. Throws scenario::ScenarioError.
ProcessContext make_context(const ScenarioOptions& so, const DdsCliOptions& dso);

/// Set by SIGINT or SIGTERM (handlers installed on first call).
const std::atomic<bool>& stop_requested();

/// Set by SIGUSR1 (`kill -USR1 PID`): the endpoint loop logs, once, where this process is and
/// what it waits for (LoopOptions::report), and clears it. The handler is installed with
/// stop_requested's.
std::atomic<bool>& report_requested();

/// For a process that takes over from a lost one of the same name (the leader or the monitor,
/// --resume): until the lost one's lease has run out everywhere, the others still bind the name
/// to it and refuse what we send (and what they refused would not come again). Waits until
/// this process sees it go too (its lease runs out here as there), at most three leases, then
/// half a lease more for the others' lease checks.
void wait_until_gone(dds::DdsBus& bus, dds::Role role, double lease_seconds,
                     const std::atomic<bool>& stop);

/// Writes this process's DDS counters and losses as JSON to `path` (nothing if empty).
void write_stats(const std::string& path, dds::DdsBus& bus, const dds::LoopStats& stats,
                 dds::LoopResult result);

/// Records `status` as this process's exit status, its work done (results written, samples
/// acknowledged or given up on), and returns it. From then on an abort ends the process with
/// that status and a line on stderr that says so, instead of a crash: Fast DDS 2.9.1 can abort
/// in its participant lease timer while peers leave at the end of a run (the timer reads the
/// proxy of a peer whose removal has just cleared it, and
/// PDP::check_remote_participant_liveliness asserts; seen in a two-host run at load 10).
/// `who` names the process in that line.
int work_done(int status, const std::string& who);

/// Prints why a loop ended (if it did not finish) and returns the exit status (work_done).
int exit_status(dds::LoopResult r, const std::string& who);
/// The same, with the reason a process refused to start (bad input: exit 2).
int exit_status(dds::LoopResult r, const std::string& who, const dds::LoopStats& stats);

}  // namespace flockmap::runtime
