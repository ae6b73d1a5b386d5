#include "flockmap/plot/results_data.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include <fmt/format.h>

#include "flockmap/plot/csv_table.hpp"
#include "flockmap/plot/results_error.hpp"

namespace flockmap::plot {

namespace {

bool is_whole(double v) { return std::isfinite(v) && v == std::floor(v) && std::abs(v) < 9e15; }

core::Step to_step(const CsvTable& t, std::size_t row, double v) {
  if (!is_whole(v) || v < 0.0) {
    throw ResultsError(t.file(), t.line(row), fmt::format("step {} is not a whole number >= 0", v));
  }
  return static_cast<core::Step>(v);
}

}  // namespace

bool Track::ever_informed() const {
  return std::find(informed.begin(), informed.end(), true) != informed.end();
}

MapData read_map(const std::filesystem::path& file, const core::Grid& grid) {
  const CsvTable t =
      CsvTable::read(file, {"x", "y", "truth", "estimate", "confidence", "centralized"});
  const auto cells = static_cast<std::size_t>(grid.size());
  if (t.rows() != cells) {
    throw ResultsError(file, t.rows() > cells ? t.line(cells) : 0,
                       fmt::format("expected {} rows (a {} x {} grid), found {}", cells, grid.nx(),
                                   grid.ny(), t.rows()));
  }
  const auto& x = t.column("x");
  const auto& y = t.column("y");
  const double tolerance = 1e-6 * grid.spacing();
  for (std::size_t k = 0; k < cells; ++k) {
    const core::Vec2 c = grid.centre(static_cast<core::CellId>(k));
    if (!(std::abs(x[k] - c.x()) <= tolerance && std::abs(y[k] - c.y()) <= tolerance)) {
      throw ResultsError(file, t.line(k),
                         fmt::format("cell {} is at ({}, {}), expected the grid centre ({}, {})", k,
                                     x[k], y[k], c.x(), c.y()));
    }
  }
  const auto& truth = t.column("truth");
  for (std::size_t k = 0; k < cells; ++k) {
    if (!std::isfinite(truth[k])) {
      throw ResultsError(file, t.line(k), "the true field is not a finite number");
    }
  }
  return MapData{grid, truth, t.column("estimate"), t.column("confidence"),
                 t.column("centralized")};
}

TrajectoryData read_trajectories(const std::filesystem::path& file, int agents) {
  const CsvTable t = CsvTable::read(
      file, {"step", "agent", "x", "y", "vx", "vy", "informed", "target_x", "target_y"});
  const auto& step = t.column("step");
  const auto& agent = t.column("agent");
  const auto& x = t.column("x");
  const auto& y = t.column("y");
  const auto& informed = t.column("informed");
  const auto& tx = t.column("target_x");
  const auto& ty = t.column("target_y");

  TrajectoryData d;
  d.agents.resize(static_cast<std::size_t>(std::max(agents, 0)));
  for (std::size_t a = 0; a < d.agents.size(); ++a) {
    d.agents[a].agent = static_cast<core::AgentId>(a);
    d.agents[a].steps.reserve(t.rows() / d.agents.size() + 1);
    d.agents[a].q.reserve(t.rows() / d.agents.size() + 1);
  }
  for (std::size_t r = 0; r < t.rows(); ++r) {
    const core::Step s = to_step(t, r, step[r]);
    if (!is_whole(agent[r]) || agent[r] < 0 || agent[r] >= agents) {
      throw ResultsError(
          file, t.line(r),
          fmt::format("agent {} is not an agent id (0 to {})", agent[r], agents - 1));
    }
    if (informed[r] != 0.0 && informed[r] != 1.0) {
      throw ResultsError(file, t.line(r),
                         fmt::format("informed is {}, expected 0 or 1", informed[r]));
    }
    if (d.steps.empty() || s > d.steps.back()) {
      d.steps.push_back(s);
      d.target.emplace_back(tx[r], ty[r]);
    } else if (s < d.steps.back()) {
      throw ResultsError(
          file, t.line(r),
          fmt::format("step {} after step {}: rows must be in step order", s, d.steps.back()));
    }
    Track& track = d.agents[static_cast<std::size_t>(agent[r])];
    if (!track.steps.empty() && track.steps.back() == s) {
      throw ResultsError(file, t.line(r),
                         fmt::format("agent {} appears twice at step {}", track.agent, s));
    }
    track.steps.push_back(s);
    track.q.emplace_back(x[r], y[r]);
    track.informed.push_back(informed[r] == 1.0);
  }
  if (d.steps.empty()) throw ResultsError(file, 0, "no rows");
  return d;
}

SeriesData read_series(const std::filesystem::path& file) {
  const CsvTable t =
      CsvTable::read(file, {"step", "rmse", "coverage", "centralized_rmse", "tracking_error"});
  SeriesData d;
  const auto& step = t.column("step");
  for (std::size_t r = 0; r < t.rows(); ++r) {
    const core::Step s = to_step(t, r, step[r]);
    if (!d.step.empty() && s <= d.step.back()) {
      throw ResultsError(file, t.line(r),
                         fmt::format("step {} does not follow step {}", s, d.step.back()));
    }
    d.step.push_back(s);
  }
  if (d.step.empty()) throw ResultsError(file, 0, "no rows");
  d.rmse = t.column("rmse");
  d.coverage = t.column("coverage");
  d.centralized_rmse = t.column("centralized_rmse");
  d.tracking_error = t.column("tracking_error");
  return d;
}

ResultsData read_results(const std::filesystem::path& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) {
    throw ResultsError(dir, 0, "not a results folder (no such directory)");
  }
  const std::filesystem::path yaml = dir / "scenario.yaml";
  if (!std::filesystem::exists(yaml, ec)) throw ResultsError(yaml, 0, "missing");
  std::optional<scenario::Scenario> s;
  std::optional<core::Grid> grid;
  try {
    s = scenario::load_scenario(yaml.string());
    grid = s->make_grid();
  } catch (const scenario::ScenarioError& e) {
    throw ResultsError(yaml, 0, e.key() + ": " + e.reason());
  }
  MapData map = read_map(dir / "map.csv", *grid);
  TrajectoryData trajectories = read_trajectories(dir / "trajectories.csv", std::max(s->agents.capacity, s->agents.count));
  SeriesData series = read_series(dir / "series.csv");
  return ResultsData{std::move(*s), std::move(map), std::move(trajectories), std::move(series)};
}

}  // namespace flockmap::plot
