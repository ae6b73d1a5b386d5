#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "flockmap/monitor/journal.hpp"
#include "flockmap/monitor/monitor_node.hpp"
#include "flockmap/monitor/monitor_runner.hpp"
#include "flockmap/monitor/results.hpp"
#include "flockmap/protocol/schedule.hpp"

namespace flockmap::monitor {

/// What a monitor keeps in its results folder (checkpoint.json) so that one restarted
/// mid-run (`flockmap-monitor --resume`) takes up where it was and ends with the same files:
/// everything it accumulated, which no one else holds (the centralised baseline sums every
/// measurement of the run; the agents keep only the last few). What came after the
/// checkpoint's step it reads again from the agents' and the leader's histories, which the
/// leader's pacing keeps within reach (SYSTEM.md, "A restarted monitor").
struct Checkpoint {
  core::Step step = -1;  ///< the last step it had completed
  MonitorState node;
  std::vector<protocol::ViewChange> membership;  ///< every change adopted, in order
  std::uint64_t late = 0;                        ///< changes learned late until then
  std::vector<Gap> gaps;                         ///< samples gone without until then
  std::vector<Journal::InformedChange> informed_changes;
  ResultsWriter::Offsets files;
  double wall_seconds = 0.0;            ///< the run's time until then
  std::vector<core::Step> resumed_at;   ///< steps at which earlier restarts took up the run
};

/// Reads `dir`/checkpoint.json. Throws std::runtime_error naming the file and what is wrong
/// (missing, unreadable, another grid, a cell or agent out of range).
Checkpoint read_checkpoint(const std::filesystem::path& dir, const core::Grid& grid, int capacity);
/// Writes `dir`/checkpoint.json atomically (a temporary file, renamed).
void write_checkpoint(const std::filesystem::path& dir, const Checkpoint& c);

/// A sink that writes a checkpoint after every step at which the map is published (the
/// leader's pacing is measured from those steps). Put it after the writer and the journal.
class Checkpointer final : public StepSink {
 public:
  Checkpointer(const MonitorNode& node, const MonitorRunner& runner, ResultsWriter& writer,
               const Journal& journal, const protocol::Schedule& schedule, Checkpoint resumed = {});
  void on_step(const std::vector<protocol::Pose>& poses, const protocol::LeaderState& leader,
               const SeriesRow& row) override;
  /// The run's time so far, this process's and the ones before it.
  double wall_seconds() const;
  const std::vector<core::Step>& resumed_at() const { return resumed_at_; }

 private:
  const MonitorNode& node_;
  const MonitorRunner& runner_;
  ResultsWriter& writer_;
  const Journal& journal_;
  protocol::Schedule schedule_;
  double wall_before_;
  std::vector<core::Step> resumed_at_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace flockmap::monitor
