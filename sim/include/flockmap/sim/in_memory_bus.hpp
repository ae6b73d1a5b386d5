#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "flockmap/core/random.hpp"
#include "flockmap/protocol/bus.hpp"
#include "flockmap/protocol/mailbox.hpp"

namespace flockmap::sim {

/// Samples published on each topic of an in-memory hub (every delivery is to every reader
/// except leader commands, which go to their recipient only).
struct TopicCounts {
  std::uint64_t pose = 0, iterate = 0, iterate_cells = 0, leader_command = 0, role = 0,
                leader_state = 0, measurement = 0, estimate = 0;
};

/// The reference transport: one process, every endpoint sees every broadcast sample at once;
/// leader commands reach their recipient only. Its failure detector is the owner's word:
/// set_down() marks an agent that stopped (killed or paused); every endpoint suspects it once
/// detect_passes() passes (tick()) have gone by, and no longer once it is up again.
class InMemoryHub {
 public:
  /// Endpoints for agent ids 0 .. capacity-1.
  explicit InMemoryHub(int capacity);
  ~InMemoryHub();
  InMemoryHub(const InMemoryHub&) = delete;
  InMemoryHub& operator=(const InMemoryHub&) = delete;

  /// The endpoint of agent `id` (receives its own leader commands).
  protocol::Bus& agent(core::AgentId id);
  /// The endpoint of the leader or the monitor (no leader commands).
  protocol::Bus& observer();

  /// The failure detector (see the class comment).
  void set_down(core::AgentId a, bool down);
  bool down(core::AgentId a) const;
  void tick() { ++pass_; }
  bool suspected(core::AgentId a) const;
  void set_detect_passes(int passes) { detect_passes_ = passes; }
  int detect_passes() const { return detect_passes_; }
  /// Whether an agent is down and not yet suspected (the swarm waits for the detector).
  bool detection_pending() const;

  /// Drops samples of steps before `step` (when every endpoint is past them).
  void release_before(core::Step step);

  /// From now on published samples are held back and delivered by pump() in a random order
  /// (seeded), like a network that delays and reorders: results must not change.
  void enable_jitter(std::uint64_t seed);
  /// Delivers a random part (at least one) of the held-back samples; returns how many.
  std::size_t pump();
  std::size_t pending() const { return pending_.size(); }
  const TopicCounts& counts() const { return counts_; }

 private:
  class Endpoint;
  friend class Endpoint;

  int capacity_;
  std::vector<long> down_since_;  ///< per agent: the pass it went down, or -1
  long pass_ = 0;
  int detect_passes_ = 20;
  protocol::Mailbox shared_;
  std::map<core::AgentId, protocol::Mailbox> commands_;
  std::map<core::AgentId, std::unique_ptr<Endpoint>> agent_endpoints_;
  std::unique_ptr<Endpoint> observer_;
  TopicCounts counts_;
  std::unique_ptr<core::Rng> jitter_;
  std::vector<std::function<void()>> pending_;

  // Into `box` at once, or (with jitter) later, by pump(); no copy on the direct path.
  template <class Msg>
  void deliver(protocol::Mailbox& box, const Msg& m) {
    if (!jitter_) {
      box.put(m);
    } else {
      pending_.emplace_back([&box, m] { box.put(m); });
    }
  }
};

}  // namespace flockmap::sim
