#include "flockmap/monitor/locality_audit.hpp"

namespace flockmap::monitor {

void LocalityAudit::on_step(const std::vector<protocol::Pose>& poses,
                            const protocol::LeaderState& /*leader*/, const SeriesRow& /*row*/) {
  const double r2 = range_ * range_;
  const double w = range_ + bound_;
  for (const protocol::Pose& i : poses) {
    for (const protocol::Pose& j : poses) {
      if (i.agent == j.agent) continue;
      ++others_;
      const auto before = previous_.find(j.agent);
      const bool waited = before == previous_.end() || (i.q - before->second).norm() <= w;
      waited_ += waited ? 1 : 0;
      if (!waited && (i.q - j.q).squaredNorm() <= r2) ++violations_;
    }
  }
  previous_.clear();
  for (const protocol::Pose& p : poses) previous_[p.agent] = p.q;
}

}  // namespace flockmap::monitor
