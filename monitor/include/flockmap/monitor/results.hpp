#pragma once

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "flockmap/monitor/journal.hpp"
#include "flockmap/monitor/monitor_node.hpp"
#include "flockmap/monitor/monitor_runner.hpp"
#include "flockmap/protocol/membership.hpp"
#include "flockmap/protocol/schedule.hpp"
#include "flockmap/scenario/scenario.hpp"

namespace flockmap::monitor {

/// Appends x with the fewest digits that read back as the same double ("nan" if NaN).
void append_number(std::string& out, double x);

/// Writes a results folder: scenario.yaml, trajectories.csv and series.csv as the run goes,
/// map.csv and metrics.json at the end. Every number round-trips; unknown is `nan` in CSV and
/// null in JSON (JSON has no NaN).
class ResultsWriter final : public StepSink {
 public:
  /// Creates `dir` (and its parents) and opens the per-step files. Throws std::runtime_error
  /// naming the path if it cannot.
  ResultsWriter(std::filesystem::path dir, const scenario::Scenario& scenario);

  /// Where a run's per-step files stood at a step (after flush()).
  struct Offsets {
    std::uintmax_t trajectories = 0, series = 0;
  };
  /// Takes up the per-step files of `dir` where they stood at `at` (they are cut back to it:
  /// rows written after it are written again), for a monitor that resumes a run. Throws
  /// std::runtime_error naming the file if it is missing or shorter.
  ResultsWriter(std::filesystem::path dir, Offsets at);

  /// Writes out what the per-step files buffer; returns where they stand. Throws if a write
  /// failed.
  Offsets flush();

  void on_step(const std::vector<protocol::Pose>& poses, const protocol::LeaderState& leader,
               const SeriesRow& row) override;

  /// map.csv: x, y, truth, estimate, confidence, centralised estimate per cell.
  void write_map(const MonitorNode& node);
  /// metrics.json; `extra` keys (wall_seconds, transport counters ...) are merged in.
  void write_metrics(const nlohmann::json& metrics);
  /// Flushes and closes the per-step files; throws if a write failed.
  void close();

  const std::filesystem::path& dir() const { return dir_; }

 private:
  std::ofstream open(const std::string& name);
  std::ofstream reopen(const std::string& name, std::uintmax_t size);

  std::filesystem::path dir_;
  std::ofstream trajectories_;
  std::ofstream series_;
  std::string buffer_;
  Offsets written_;  ///< bytes in each per-step file (tellp() is not defined in append mode)
};

/// The metrics every run reports (the keys of the foundation issue), from the summary.
nlohmann::json metrics_json(const scenario::Scenario& s, const RunSummary& summary);

/// lost_agents, joined_agents and drops of metrics.json, from the membership changes the swarm
/// agreed on (the monitor's own failure detector may never have fired: it stops waiting for
/// an agent once its leave is agreed); `reasons`: why an agent was lost, where this process
/// saw it.
nlohmann::json membership_json(const std::set<protocol::ViewChange>& history,
                               const protocol::Schedule& schedule,
                               const std::map<core::AgentId, std::string>& reasons);

/// informed_changes of metrics.json.
nlohmann::json informed_json(const std::vector<Journal::InformedChange>& changes);

/// monitor_gaps of metrics.json: [{agent, first_step, last_step, samples}].
nlohmann::json gaps_json(const std::vector<Gap>& gaps);
/// The incomplete_reason of a run that reached its last step with gaps, naming every agent
/// and its steps.
std::string describe_gaps(const std::vector<Gap>& gaps);

/// {"agent id": cells of the global map whose estimate is that agent's}: who built the map.
nlohmann::json cells_by_agent(const core::GlobalMap& map);

}  // namespace flockmap::monitor
