#include "flockmap/monitor/journal.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace flockmap::monitor {

Journal::Journal(core::Step total) : total_(total), every_(std::max<core::Step>(1, total / 200)) {}

void Journal::on_step(const std::vector<protocol::Pose>& /*poses*/,
                      const protocol::LeaderState& leader, const SeriesRow& row) {
  if (leader.informed != informed_) {
    informed_ = leader.informed;
    changes_.push_back({row.step, informed_});
  }
  if (row.step % every_ == 0 || row.step + 1 == total_) {
    std::printf("progress step=%lld total=%lld coverage=%.6f rmse=%.6f members=%d\n",
                static_cast<long long>(row.step + 1), static_cast<long long>(total_),
                row.coverage, std::isnan(row.rmse) ? -1.0 : row.rmse, row.members);
    std::fflush(stdout);
  }
}

void Journal::restore(std::vector<InformedChange> changes) {
  changes_ = std::move(changes);
  informed_ = changes_.empty() ? std::vector<core::AgentId>{} : changes_.back().second;
}

}  // namespace flockmap::monitor
