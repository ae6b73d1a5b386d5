#pragma once

#include <utility>
#include <vector>

#include "flockmap/monitor/monitor_runner.hpp"

namespace flockmap::monitor {

/// Progress lines on stdout, read by `flockmap run` (and people): "progress step=S total=T
/// coverage=C rmse=R members=M", about 200 in a run and one at the last step. Also keeps the
/// informed set each time it changes (metrics.json's informed_changes).
class Journal final : public StepSink {
 public:
  using InformedChange = std::pair<core::Step, std::vector<core::AgentId>>;

  explicit Journal(core::Step total);
  void on_step(const std::vector<protocol::Pose>& poses, const protocol::LeaderState& leader,
               const SeriesRow& row) override;

  const std::vector<InformedChange>& informed_changes() const { return changes_; }
  /// Takes up where a checkpoint left off.
  void restore(std::vector<InformedChange> changes);

 private:
  core::Step total_, every_;
  std::vector<core::AgentId> informed_;
  std::vector<InformedChange> changes_;
};

}  // namespace flockmap::monitor
