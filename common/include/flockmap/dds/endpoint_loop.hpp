#pragma once

#include <atomic>
#include <chrono>
#include <cstdio>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <spdlog/spdlog.h>

#include "flockmap/dds/dds_bus.hpp"
#include "flockmap/dds/topics.hpp"
#include "flockmap/scenario/scenario.hpp"

namespace flockmap::dds {

struct LoopOptions {
  /// How long to wait for everyone to appear before step 0.
  double startup_seconds = 60.0;
  /// A peer we wait for that sends nothing for this long is dropped. Generous: on 2 cores
  /// with 50 processes a round can take 100 ms, and a killed peer is noticed sooner, by its
  /// participant lease (DdsOptions::lease_seconds).
  double peer_timeout_seconds = 30.0;
  /// Whether this endpoint cannot go on without the leader; whether it waits for the monitor
  /// to appear before step 0 (the leader does: it paces the swarm by the monitor's map). No
  /// one stops when the monitor goes: a restarted one takes up the run.
  bool needs_leader = true;
  bool needs_monitor = true;
  /// This agent joins a running swarm: it waits for nobody at start-up.
  bool joining = false;
  /// This process's resolved scenario (scenario::to_yaml). Announced at start; a process other
  /// than the leader refuses to start (LoopResult::refused) if the leader's differs. Empty:
  /// neither (tests of the loop alone).
  std::string scenario_yaml;
  /// What the runner is doing, for the log when a wait times out (may be empty).
  std::function<std::string()> describe;
  /// When set (runtime::report_requested, by SIGUSR1), the loop logs `describe` at its next
  /// turn and clears it: where a live process is, without waiting for a timeout. May be null.
  std::atomic<bool>* report = nullptr;
  /// Called when the runner has waited a whole timeout for agents this process already
  /// suspects (the monitor waits for those, and an agent that suspects every other member:
  /// MonitorRunner::give_up, AgentRunner::give_up). Empty: none.
  std::function<void(const std::vector<core::AgentId>&)> give_up;
};

enum class LoopResult { finished, interrupted, leader_lost, monitor_lost, refused, name_taken };

const char* describe(LoopResult r);

/// Counts of what went wrong, for metrics and summaries.
struct LoopStats {
  std::uint64_t timeouts = 0;  ///< peers dropped by peer_timeout_seconds
  std::string refused;         ///< why this process refused to start or stopped (refused,
                               ///< name_taken)
  std::uint64_t speed_clamps = 0;  ///< (agent) steps its velocity was clamped to max_speed
  /// (agent) member poses it went on without (local waiting: AgentRunner::distant), of all
  /// the other members' poses of its steps.
  std::uint64_t poses_not_waited_for = 0;
  std::uint64_t member_poses = 0;
  /// (agent) members it went on without at a step, suspecting them, that then answered and
  /// stayed (AgentRunner::went_without): (member, step) pairs.
  std::vector<std::pair<core::AgentId, core::Step>> went_without;
};

/// An agent or the leader that has finished stays until the monitor's final map is out (at
/// most a peer timeout): its samples live only as long as its participant, and a monitor
/// restarted near the end reads them there. An agent stays as long as the leader does, too
/// (at most three timeouts): a leader whose monitor is away holds at its gate for a timeout
/// before it sends its last states, and stays a timeout after that, and a monitor restarted
/// meanwhile needs the agents' samples as much as the leader's. Nothing a live monitor does
/// waits on this.
inline void keep_for_monitor(DdsBus& bus, const LoopOptions& o, const std::atomic<bool>& stop) {
  if (bus.role() != Role::agent && bus.role() != Role::leader) return;
  bus.watch_map();
  const auto start = std::chrono::steady_clock::now();
  const auto timeout = std::chrono::duration<double>(o.peer_timeout_seconds);
  const auto deadline = start + timeout;
  const auto longest = start + 3 * timeout;
  bool said = false;
  while (!stop) {
    const auto now = std::chrono::steady_clock::now();
    const bool leader_stays = bus.role() == Role::agent && bus.seen(Role::leader) &&
                              !bus.gone(Role::leader);
    if (now >= longest || (now >= deadline && !leader_stays)) return;
    bus.receive();
    if (bus.final_map_seen()) return;
    if (!said && now - start > std::chrono::seconds(2)) {
      said = true;
      spdlog::info("finished; keeping this process's samples until the monitor's final map is "
                   "out (at most {} s{})",
                   o.peer_timeout_seconds,
                   bus.role() == Role::agent ? ", or as long as the leader stays" : "");
    }
    bus.wait(std::chrono::milliseconds(20), bus.events());
  }
}

/// "1,4,5": agent ids for the log.
inline std::string joined(const std::vector<core::AgentId>& ids) {
  std::string out;
  for (core::AgentId a : ids) out += (out.empty() ? "" : ",") + std::to_string(a);
  return out;
}

/// Whether a role's name is used by two live participants (DdsBus::name_taken_twice): then
/// this process stops (name_taken), saying which, since it cannot tell whose samples are
/// whose.
inline bool taken_twice(const DdsBus& bus, LoopStats& stats) {
  const std::string which = bus.name_taken_twice();
  if (which.empty()) return false;
  stats.refused = "two live participants use the name " + which +
                  ": an impostor, or a process started twice with the same role and id; "
                  "without --secure a name proves nothing, so this process stops";
  return true;
}

/// Runs `runner` (AgentRunner, LeaderRunner or MonitorRunner) to the end over `bus`: waits
/// for the swarm to appear, then polls, flushes and waits in turn. Every wait is bounded.
/// `stop` ends it early (interrupted). `after_poll` (may be empty) runs after every poll that
/// progressed.
template <class Runner>
LoopResult run_endpoint(Runner& runner, DdsBus& bus, int agents, const LoopOptions& o,
                        const std::atomic<bool>& stop, LoopStats& stats,
                        const std::function<void()>& after_poll = {}) {
  using clock = std::chrono::steady_clock;
  const auto tick = std::chrono::milliseconds(20);
  const std::string me = participant_name(bus.role());
  {
    // Start-up: everyone this endpoint needs is discovered (samples sent before a reader
    // matched still arrive: every topic is transient-local).
    if (!o.scenario_yaml.empty()) {
      bus.publish_config(o.scenario_yaml);
      bus.flush();
    }
    bus.receive();
    const auto deadline = clock::now() + std::chrono::duration<double>(o.startup_seconds);
    bool config_checked = o.scenario_yaml.empty() || bus.role() == Role::leader;
    while (!stop) {
      if (taken_twice(bus, stats)) return LoopResult::name_taken;
      if (!config_checked && bus.leader_scenario() != nullptr) {
        config_checked = true;
        if (bus.leader_version() != wire::PROTOCOL_VERSION) {
          stats.refused = "the leader speaks protocol version " +
                          std::to_string(bus.leader_version()) + ", this process version " +
                          std::to_string(wire::PROTOCOL_VERSION);
          return LoopResult::refused;
        }
        const std::string diff = scenario::first_difference(o.scenario_yaml, *bus.leader_scenario());
        if (!diff.empty()) {
          stats.refused = "this process's scenario differs from the leader's at " + diff;
          return LoopResult::refused;
        }
      }
      const bool agents_in = o.joining || bus.agents_seen() + (bus.role() == Role::agent ? 1 : 0) >= agents;
      const bool leader_in =
          !o.needs_leader || bus.role() == Role::leader || bus.seen(Role::leader);
      const bool monitor_in =
          !o.needs_monitor || bus.role() == Role::monitor || bus.seen(Role::monitor);
      if (agents_in && leader_in && monitor_in && config_checked) break;
      if (clock::now() > deadline) {
        if (!leader_in) return LoopResult::leader_lost;
        if (!monitor_in) return LoopResult::monitor_lost;
        for (core::AgentId a = 0; a < agents; ++a) {
          const bool self = bus.role() == Role::agent && a == bus.id();
          if (!self && !bus.seen(Role::agent, a)) {
            bus.declare_lost(a, "never joined the swarm");
          }
        }
        break;
      }
      bus.wait(tick, bus.events());
    }
  }
  auto last_progress = clock::now();
  const auto started = clock::now();  // the start-up's end
  bool leader_gone = false;  // since leader_gone_since
  clock::time_point leader_gone_since = clock::now();
  int ambiguous = 0;
  int silent_periods = 0;
  int give_up_waits = 0;  // timeouts the monitor waited for the swarm to agree on a loss
  int behind_waits = 0;   // timeouts waited because someone we do not wait for is further behind
  int running_waits = 0;  // timeouts waited because those we wait for still run
  while (true) {
    bool progressed = false;
    bool done = false;
    std::uint64_t seen_events = 0;
    {
      bus.receive();
      bus.keep_running();
      seen_events = bus.events();
      if (stop) return LoopResult::interrupted;
      if (o.report != nullptr && o.report->exchange(false) && o.describe) {
        spdlog::info("asked where it is: {}", o.describe());
      }
      if (taken_twice(bus, stats)) return LoopResult::name_taken;
      progressed = runner.poll();
      if (progressed && after_poll) after_poll();
      done = runner.finished();
      bus.await(progressed || done ? std::vector<core::AgentId>{} : runner.waiting_for());
      if (!progressed && !done) {
        // The leader leaves when it has sent its last step; only if we still wait for it
        // does its going matter. A runner that waits for agents does not (yet): the monitor
        // gathering the last estimates after the leader left in good order, for one.
        // A lost leader may be restarted (flockmap run does): give it a timeout's time.
        if (o.needs_leader && bus.role() != Role::leader && bus.gone(Role::leader) &&
            runner.waiting_for().empty()) {
          if (!leader_gone) leader_gone_since = clock::now();
          leader_gone = true;
          if (clock::now() - leader_gone_since >
              std::chrono::duration<double>(o.peer_timeout_seconds)) {
            return LoopResult::leader_lost;
          }
        } else {
          leader_gone = false;
        }
        const auto now = clock::now();
        const bool timed_out =
            now - last_progress > std::chrono::duration<double>(o.peer_timeout_seconds);
        // The start-up ends once every participant has been seen, but their endpoints are
        // matched after that, each way on its own (measured, 50 agents on 2 cores: an agent's
        // beacon writer was matched with every reader 6 to 42 s after its start-up ended),
        // and the poses of step 0 come only once both ways are. An agent that has sent us
        // nothing yet is not silent but still being discovered: at step 0 an agent or the
        // leader gives it the start-up's time again, then the rules below (one that died is
        // suspected by its lease, and not waited for; measured, the leader timed out on an
        // agent at step 0 in 1 of 3 runs without this). The monitor waits for a suspect
        // anyway, until the swarm agrees it left.
        std::vector<core::AgentId> unheard;
        if (timed_out && bus.role() != Role::monitor && runner.step() == 0 && !o.joining &&
            now - started < std::chrono::duration<double>(o.startup_seconds)) {
          for (core::AgentId a : runner.waiting_for()) {
            if (!bus.heard_from(a)) unheard.push_back(a);
          }
        }
        if (!unheard.empty()) {
          spdlog::warn("step 0: nothing yet from agents {} (their endpoints are still being "
                       "discovered); waiting on",
                       joined(unheard));
          last_progress = now;
        } else if (timed_out) {
          if (o.describe) spdlog::warn("no progress for {} s: {}", o.peer_timeout_seconds, o.describe());
          // Only the ones furthest behind: the others are most likely waiting on them, and
          // dropping them too would take the whole swarm apart. If everyone we wait for
          // stopped at the same point, we cannot tell (a leader or monitor sees no consensus
          // rounds): the agents, who can, will sort it out; give them a few more periods.
          // Even when they did not, the one furthest behind may be waiting on another one we
          // wait for (an iterate of the hung one lost on the way: measured, an informed
          // neighbour of a hung agent was dropped with it in 2 of 9 runs): several silent at
          // once get one more period, in which the agents that wait on just one decide.
          const auto& waiting = runner.waiting_for();
          std::vector<core::AgentId> suspects;
          for (core::AgentId a : waiting) {
            if (bus.suspected(a)) suspects.push_back(a);
          }
          // The monitor gives up on a suspect's samples only once the swarm cannot agree that
          // it left: while other agents answer, the agreement may just be late (an agent that
          // waits a timeout of its own for the same one holds up the steps that carry it:
          // measured in CI, a monitor gave up 14 ms before such an agent went on), so it
          // waits up to three more timeouts. With no one left to agree, one is enough.
          const bool swarm_may_agree = bus.role() == Role::monitor && !suspects.empty() &&
                                       bus.others_answer(suspects) && give_up_waits < 3;
          if (swarm_may_agree) {
            ++give_up_waits;
            const std::string ids = joined(suspects);
            spdlog::warn("step {}: agents {} are lost; waiting for the swarm to agree that they "
                         "left ({} of 3)",
                         runner.step(), ids, give_up_waits);
          } else if (o.give_up && !suspects.empty()) {
            const std::string ids = joined(suspects);
            if (bus.role() == Role::monitor) {
              spdlog::warn("step {}: giving up on the samples of agents {}: lost, and the swarm "
                           "did not agree that they left; the results will say so",
                           runner.step(), ids);
            } else {
              spdlog::warn("step {}: every other member ({}) is silent; going on without them",
                           runner.step(), ids);
            }
            o.give_up(suspects);
          }
          // Their processes say whether they run (their consensus writers' liveliness): one
          // that stopped (hung, paused, cut off) is dropped now; while the others run they
          // are waiting themselves, on someone whose neighbours will drop it (measured: with
          // only the rules below, every agent of a 7-agent swarm waited four timeouts for a
          // hung one, and one that waited on its neighbour came within 10 ms of dropping that
          // healthy neighbour). A process that runs yet never sends what we wait for gets one
          // more timeout, then the rules below: the ones that wait on a stopped one time out
          // at about the same moment as we do, and a cycle of agents that all run and wait
          // (after two were killed, say) must not hold the swarm three timeouts more.
          std::vector<core::AgentId> stopped, running;
          for (core::AgentId a : waiting) {
            const auto r = bus.running(a);
            if (r == PeerTracker::Running::stopped) stopped.push_back(a);
            if (r == PeerTracker::Running::yes) running.push_back(a);
          }
          const auto lag = bus.laggards(waiting);
          const int patience = lag.size() == waiting.size() ? 3 : 1;
          // Local waiting: the one that stopped may be one we do not wait for, further behind
          // than those we do, which wait on it (measured: a hung agent's neighbours' neighbours
          // dropped its neighbours, 2 agents falsely in CI). Those that wait on it decide.
          const core::AgentId elsewhere = bus.behind_elsewhere(lag);
          if (!stopped.empty()) {
            behind_waits = 0;
            ambiguous = 0;
            running_waits = 0;
            for (core::AgentId a : stopped) {
              ++stats.timeouts;
              spdlog::warn("step {}: timed out waiting for agent {}, whose process stopped "
                           "(no liveliness for {} s)",
                           runner.step(), a, kRunningLease);
              bus.declare_lost(a, "sent nothing we waited for in " +
                                      std::to_string(static_cast<int>(o.peer_timeout_seconds)) +
                                      " s, and its process stopped");
            }
          } else if (!running.empty() && running_waits < 1) {
            ++running_waits;
            spdlog::warn("step {}: the agents we wait for ({}) went quiet, but {} still run: they "
                         "are waiting too; waiting on for one more timeout",
                         runner.step(), joined(waiting), joined(running));
          } else if (elsewhere >= 0 && behind_waits < 3) {
            ++behind_waits;
            const std::string ids = joined(waiting);
            spdlog::warn("step {}: the agents we wait for ({}) went quiet, and agent {} is further "
                         "behind than they are; waiting on",
                         runner.step(), ids, elsewhere);
          } else if (waiting.size() > 1 && ambiguous < patience) {
            ++ambiguous;
            const std::string ids = joined(waiting);
            spdlog::warn("step {}: the agents we wait for ({}) all went quiet; waiting on",
                         runner.step(), ids);
          } else {
            behind_waits = 0;
            ambiguous = 0;
            running_waits = 0;
            for (core::AgentId a : lag) {
              ++stats.timeouts;
              spdlog::warn("step {}: timed out waiting for agent {}", runner.step(), a);
              bus.declare_lost(a, "sent nothing we waited for in " +
                                      std::to_string(static_cast<int>(o.peer_timeout_seconds)) +
                                      " s");
            }
          }
          // Waiting for no agent: for the leader (an agent or the monitor), or for the monitor
          // to catch up (the leader). Neither has left (that is checked above); give a slow
          // one a few periods, a silent one no more. A leader whose process runs is waiting
          // itself, and its own waits are bounded: wait on (measured, 100 agents on 2 cores,
          // the leader's step 0 took 3.4 minutes of discovery, and the monitor had stopped
          // after 2.5, "the leader was lost", while the leader ran).
          const bool leader_waits = waiting.empty() && bus.role() != Role::leader &&
                                    bus.leader_running() == PeerTracker::Running::yes;
          if (leader_waits) {
            silent_periods = 0;
            spdlog::warn("step {}: nothing from the leader for {} s, but its process runs: it "
                         "is waiting too; waiting on",
                         runner.step(), o.peer_timeout_seconds);
          } else if (waiting.empty() && ++silent_periods > 3) {
            return bus.role() == Role::leader ? LoopResult::monitor_lost : LoopResult::leader_lost;
          }
          if (!waiting.empty()) silent_periods = 0;
          last_progress = now;
        }
      }
    }
    bus.flush();
    if (done) {
      keep_for_monitor(bus, o, stop);
      return LoopResult::finished;
    }
    if (progressed) {
      last_progress = clock::now();
      ambiguous = 0;
      give_up_waits = 0;
      behind_waits = 0;
      running_waits = 0;
      continue;
    }
    bus.wait(tick, seen_events);  // returns at once if something came since the poll
  }
}

inline const char* describe(LoopResult r) {
  switch (r) {
    case LoopResult::finished:
      return "finished";
    case LoopResult::interrupted:
      return "interrupted";
    case LoopResult::leader_lost:
      return "the leader was lost (or never came)";
    case LoopResult::monitor_lost:
      return "the monitor was lost (or never came)";
    case LoopResult::refused:
      return "refused to start (its version or scenario differs from the leader's)";
    case LoopResult::name_taken:
      return "stopped: two live participants use one role's name";
  }
  return "?";
}

}  // namespace flockmap::dds
