#pragma once

#include <filesystem>
#include <vector>

#include "flockmap/core/grid.hpp"
#include "flockmap/core/types.hpp"
#include "flockmap/scenario/scenario.hpp"

namespace flockmap::plot {

/// map.csv: one value per grid cell, indexed by cell id; NaN where unknown.
struct MapData {
  core::Grid grid;
  std::vector<double> truth, estimate, confidence, centralized;
};

/// One agent's rows of trajectories.csv, in step order.
struct Track {
  core::AgentId agent = 0;
  std::vector<core::Step> steps;
  std::vector<core::Vec2> q;
  std::vector<bool> informed;
  bool ever_informed() const;
};

/// trajectories.csv: the distinct steps, the leader's target at each, and every agent's track.
struct TrajectoryData {
  std::vector<core::Step> steps;
  std::vector<core::Vec2> target;  ///< by index into steps
  std::vector<Track> agents;       ///< by agent id
};

/// series.csv (the columns the pictures use).
struct SeriesData {
  std::vector<core::Step> step;
  std::vector<double> rmse, coverage, centralized_rmse, tracking_error;
};

/// A results folder (written by monitor::ResultsWriter) read back.
struct ResultsData {
  scenario::Scenario scenario;
  MapData map;
  TrajectoryData trajectories;
  SeriesData series;
};

/// Each reader throws ResultsError naming the file (and line) if it is missing or malformed.
/// map.csv must hold one row per cell of `grid`, in cell order, at the cell centres.
MapData read_map(const std::filesystem::path& file, const core::Grid& grid);
/// Agent ids must be in [0, agents); steps must not decrease and each (step, agent) appear once.
TrajectoryData read_trajectories(const std::filesystem::path& file, int agents);
SeriesData read_series(const std::filesystem::path& file);
/// scenario.yaml, map.csv, trajectories.csv and series.csv of `dir`.
ResultsData read_results(const std::filesystem::path& dir);

}  // namespace flockmap::plot
