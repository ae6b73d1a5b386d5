#pragma once

#include <algorithm>
#include <string>

#include "flockmap/dds/convert.hpp"

/// Topic names and the QoS of each (the README's topic table is the public form of this).
namespace flockmap::dds {

inline constexpr const char* kPoseTopic = "flockmap/pose";
/// Not a topic: the key of an agent's second writer of kPoseTopic, the one in partition
/// kBeaconPartition (its counters in --stats are this name's).
inline constexpr const char* kPoseBeacon = "flockmap/pose (beacon)";
inline constexpr const char* kBeaconPartition = "beacon";
inline constexpr const char* kTrackTopic = "flockmap/track";
inline constexpr const char* kConsensusTopic = "flockmap/consensus";
inline constexpr const char* kLeaderTopic = "flockmap/leader";
inline constexpr const char* kRoleTopic = "flockmap/role";
inline constexpr const char* kLeaderStateTopic = "flockmap/leader_state";
inline constexpr const char* kMeasurementTopic = "flockmap/measurement";
inline constexpr const char* kEstimateTopic = "flockmap/estimate";
inline constexpr const char* kMapTopic = "flockmap/map";
inline constexpr const char* kConfigTopic = "flockmap/config";

/// How many steps the leader lets the swarm run ahead of the monitor's last published map
/// (the monitor takes no part in the lock-step, and a history it falls out of is lost to it).
inline constexpr int kMonitorLag = 40;

/// The same, for a swarm whose agents send tracks every track_every steps: the monitor
/// publishes a map only every track_every steps, and cannot get to the next one before the
/// agents have sent the track that covers it, so the window must hold two tracks (with 40 and
/// estimate_every 21 or more it did not: the swarm stalled).
inline int monitor_lag(const Limits& l) { return kMonitorLag + 2 * std::max(1, l.track_every); }

/// How many steps ahead the leader sends its commands: it sees the agents' poses in tracks,
/// up to track_every steps after the agents sent them, and they must not wait for it.
inline int leader_lookahead(const Limits& l) { return 2 * std::max(1, l.track_every) + 1; }

/// Every topic is RELIABLE and KEEP_LAST; this is what differs.
struct QosPlan {
  int depth = 1;             ///< samples kept per instance (writer and reader)
  int writer_instances = 1;  ///< instances one writer writes
  int reader_instances = 1;  ///< instances one reader may hold
  bool transient_local = true;
  /// Liveliness MANUAL_BY_TOPIC with kRunningLease, writer and reader: the writer's process
  /// asserts it while it runs (DdsBus::keep_running), so a reader tells a process that stopped
  /// from one that waits (PeerTracker::running).
  bool asserted = false;
};

/// The liveliness lease of the consensus writer and the leader's writers (QosPlan::asserted),
/// the same in every process (a
/// reader matches only a writer whose lease is no longer than its own), and how often a
/// running process asserts it: a process that stopped is seen so within 5 s, one that runs
/// but was not scheduled for 4 s is not.
inline constexpr double kRunningLease = 5.0;
inline constexpr double kRunningAssertEvery = 1.0;

/// Sized from the swarm: keyed topics hold one instance per agent (the default limit of 10
/// instances would silently drop agents beyond 10), deep enough for the lock-step lag (a
/// peer is at most one step and all rounds of a step ahead), with room for hostile keys.
inline QosPlan qos_plan(const std::string& topic, const Limits& l) {
  const int instances = 2 * l.agents + 32;
  QosPlan p;
  p.reader_instances = instances;
  if (topic == kPoseTopic || topic == kPoseBeacon) {
    p.depth = 16;  // agents and leader keep within a step of each other; a tool gets 16
  } else if (topic == kTrackTopic) {
    // The monitor may be monitor_lag() steps behind; a restarted one catches up from here.
    p.depth = (monitor_lag(l) + 24) / std::max(1, l.track_every) + 8;
  } else if (topic == kRoleTopic) {
    p.depth = 8;
  } else if (topic == kConsensusTopic) {
    p.depth = 2 * l.rounds + 8;
    p.asserted = true;
  } else if (topic == kLeaderTopic) {
    // A burst of lookahead commands per recipient must fit (KEEP_LAST would replace one not
    // yet acknowledged).
    p.depth = 2 * leader_lookahead(l) + 8;
    p.writer_instances = l.agents;
    p.asserted = true;  // an agent that waits for the leader tells one that runs
  } else if (topic == kLeaderStateTopic) {
    p.depth = monitor_lag(l) + 24;
    p.reader_instances = 1;
    p.asserted = true;  // the monitor tells a leader that waits from one that stopped
  } else if (topic == kMeasurementTopic || topic == kEstimateTopic) {
    // A restarted monitor reads again what came after its checkpoint, the step of its last
    // published map, which the swarm is at most monitor_lag() steps ahead of.
    const int every = std::max(1, topic == kMeasurementTopic ? l.sense_every : l.track_every);
    p.depth = (monitor_lag(l) + 24) / every + 8;
  } else if (topic == kConfigTopic) {
    p.depth = 1;
  } else if (topic == kMapTopic) {
    p.depth = 1;
    p.reader_instances = 1;
  }
  return p;
}

}  // namespace flockmap::dds
