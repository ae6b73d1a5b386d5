#pragma once

#include <cstdint>
#include <map>
#include <utility>
#include <vector>

#include "flockmap/sim/swarm.hpp"

namespace flockmap::sim {

/// Checks the invariant that neighbour-only poses and local waiting rest on
/// (docs/LOCALITY.md): every agent j within r of agent i at step t is in i's wait set, and i
/// reads j's pose of t at its barrier. Ground truth is every pose published (a hub tap); what
/// i read is what its runner observed. For fault-free runs (with faults, an agent may rightly
/// not count a neighbour that its view has dropped).
class NeighbourAudit final : public Tap {
 public:
  /// Watches `swarm` (before it runs), whose agents have communication range r.
  NeighbourAudit(InProcessSwarm& swarm, double r);

  void on(const protocol::Pose& m) override;

  /// Counted over the barriers so far, once every pose of their step was published.
  struct Figures {
    std::uint64_t barriers = 0;    ///< (agent, step) pose barriers passed
    std::uint64_t violations = 0;  ///< neighbours (within r at the step) missing at a barrier
    std::uint64_t neighbours = 0;  ///< neighbours at the barriers, all told
    std::uint64_t read = 0;        ///< other agents' poses read at the barriers
  };
  Figures figures() const;

 private:
  double r2_;
  std::map<core::Step, std::map<core::AgentId, core::Vec2>> published_;
  std::map<std::pair<core::Step, core::AgentId>, std::vector<core::AgentId>> read_;
};

}  // namespace flockmap::sim
