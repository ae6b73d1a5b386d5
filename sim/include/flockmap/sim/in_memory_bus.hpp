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
/// leader commands reach their recipient only. Membership is fixed (nobody dies in-process).
class InMemoryHub {
 public:
  explicit InMemoryHub(std::vector<core::AgentId> members);
  ~InMemoryHub();
  InMemoryHub(const InMemoryHub&) = delete;
  InMemoryHub& operator=(const InMemoryHub&) = delete;

  /// The endpoint of agent `id` (receives its own leader commands).
  protocol::Bus& agent(core::AgentId id);
  /// The endpoint of the leader or the monitor (no leader commands).
  protocol::Bus& observer();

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

  std::vector<core::AgentId> members_;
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
