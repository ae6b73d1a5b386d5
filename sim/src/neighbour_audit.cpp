#include "flockmap/sim/neighbour_audit.hpp"

#include <algorithm>

namespace flockmap::sim {

NeighbourAudit::NeighbourAudit(InProcessSwarm& swarm, double r) : r2_(r * r) {
  swarm.hub().set_tap(this);
  swarm.observe_poses(
      [this](core::AgentId self, core::Step t, const std::vector<protocol::Pose>& poses) {
        std::vector<core::AgentId> ids;
        ids.reserve(poses.size());
        for (const protocol::Pose& p : poses) {
          if (p.agent != self) ids.push_back(p.agent);
        }
        std::sort(ids.begin(), ids.end());
        read_[{t, self}] = std::move(ids);
      });
}

void NeighbourAudit::on(const protocol::Pose& m) { published_[m.step].emplace(m.agent, m.q); }

NeighbourAudit::Figures NeighbourAudit::figures() const {
  Figures f;
  for (const auto& [key, ids] : read_) {
    const auto& [t, self] = key;
    const auto step = published_.find(t);
    if (step == published_.end()) continue;
    const auto own = step->second.find(self);
    if (own == step->second.end()) continue;
    ++f.barriers;
    f.read += ids.size();
    for (const auto& [j, q] : step->second) {
      if (j == self || (q - own->second).squaredNorm() > r2_) continue;
      ++f.neighbours;
      if (!std::binary_search(ids.begin(), ids.end(), j)) ++f.violations;
    }
  }
  return f;
}

}  // namespace flockmap::sim
