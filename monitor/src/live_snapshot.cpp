#include "flockmap/monitor/live_snapshot.hpp"

#include <algorithm>
#include <cmath>

namespace flockmap::monitor {

namespace {

// Enough history points for a chart a few hundred pixels wide.
constexpr std::size_t kHistoryMax = 400;

nlohmann::ordered_json number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

// round(v * q) / q with q a power of ten reads back as the short decimal it is.
double rounded(double v, double q) { return std::round(v * q) / q; }

}  // namespace

LiveSnapshot::LiveSnapshot(const MonitorNode& node, const scenario::Scenario& s,
                           const protocol::Schedule& schedule)
    : node_(node),
      name_(s.name),
      steps_(schedule.steps),
      dt_(s.dt),
      comm_range_(s.agents.comm_range),
      sensing_range_(s.agents.sensing_range),
      path_(s.make_path().waypoints()),
      agents_(static_cast<std::size_t>(std::max({s.agents.count, s.agents.capacity, 0}))) {
  // One colour scale for the whole run: the true field's range, so colours do not shift as
  // the map fills in (estimates outside it are drawn at its ends).
  const auto& truth = node.truth();
  double lo = 0.0, hi = 1.0, largest = 1.0;
  if (!truth.empty()) {
    const auto [mn, mx] = std::minmax_element(truth.begin(), truth.end());
    lo = *mn;
    hi = *mx > *mn ? *mx : *mn + 1.0;
    largest = std::max({std::abs(lo), std::abs(hi), 1e-12});
  }
  scale_lo_ = lo;
  scale_hi_ = hi;
  // Five significant digits of the largest value (far finer than a colour step).
  estimate_quantum_ = std::pow(10.0, 4.0 - std::floor(std::log10(largest)));
}

void LiveSnapshot::update(const std::vector<protocol::Pose>& poses,
                          const protocol::LeaderState& leader, const SeriesRow& row) {
  std::vector<bool> present(agents_.size(), false);
  for (const auto& p : poses) {
    if (p.agent < 0 || static_cast<std::size_t>(p.agent) >= agents_.size()) continue;
    Agent& a = agents_[static_cast<std::size_t>(p.agent)];
    present[static_cast<std::size_t>(p.agent)] = true;
    a.state = State::alive;  // a dropped agent that rejoined is alive again
    a.q = p.q;
  }
  for (std::size_t i = 0; i < agents_.size(); ++i) {
    Agent& a = agents_[i];
    if (!present[i] && a.state == State::alive) {
      a.state = State::lost;
      a.lost_at = row.step;
    }
    a.informed = std::binary_search(leader.informed.begin(), leader.informed.end(),
                                    static_cast<core::AgentId>(i));
  }
  leader_ = leader;
  have_leader_ = true;
  row_ = row;
  steps_done_ = row.step + 1;

  if (row.step % history_stride_ == 0) {
    history_.push_back({row.step, row.rmse, row.coverage, row.centralized_rmse});
    if (history_.size() >= kHistoryMax) {
      // Keep every other point: the steps that are multiples of twice the stride.
      std::size_t kept = 0;
      for (std::size_t i = 0; i < history_.size(); i += 2) history_[kept++] = history_[i];
      history_.resize(kept);
      history_stride_ *= 2;
    }
  }
}

// The snapshot, version 1:
//   scenario, step (steps done), steps (total), finished, dt, wall_seconds;
//   rmse, coverage, known, cells, centralized_rmse, tracking_error, mean_neighbours,
//   components, members (the latest series row; null where unknown);
//   grid {x_min, y_min, spacing, nx, ny}; scale {lo, hi} (the colour scale);
//   estimate: per cell (k = iy * nx + ix), null where unknown;
//   agents: [{id, state: waiting|alive|lost, x, y (last known), informed, lost_at}], alive, lost;
//   leader {x, y, progress, informed} (null before the first step); path: [[x, y]...];
//   comm_range, sensing_range (per agent); history {step, rmse, coverage, centralized_rmse}.
nlohmann::ordered_json LiveSnapshot::to_json(double wall_seconds) const {
  using json = nlohmann::ordered_json;
  constexpr double kPosition = 1e4;  // positions to 0.1 mm of field units
  json j;
  j["version"] = 1;
  j["scenario"] = name_;
  j["step"] = steps_done_;
  j["steps"] = steps_;
  j["finished"] = finished();
  j["dt"] = dt_;
  j["wall_seconds"] = rounded(wall_seconds, 1e3);

  const auto& estimate = node_.global_map().estimate;
  json cells = json::array();
  int known = 0;
  for (double v : estimate) {
    if (std::isfinite(v)) {
      ++known;
      cells.push_back(rounded(v, estimate_quantum_));
    } else {
      cells.push_back(nullptr);
    }
  }
  j["rmse"] = number_or_null(row_.rmse);
  j["coverage"] = row_.coverage;
  j["known"] = known;
  j["cells"] = estimate.size();
  j["centralized_rmse"] = number_or_null(row_.centralized_rmse);
  j["tracking_error"] = number_or_null(row_.tracking_error);
  j["mean_neighbours"] = row_.mean_neighbours;
  j["components"] = row_.components;
  j["members"] = row_.members;

  const auto& g = node_.grid();
  j["grid"] = {{"x_min", g.x_min()},
               {"y_min", g.y_min()},
               {"spacing", g.spacing()},
               {"nx", g.nx()},
               {"ny", g.ny()}};
  j["scale"] = {{"lo", scale_lo_}, {"hi", scale_hi_}};
  j["estimate"] = std::move(cells);

  json agents = json::array();
  int alive = 0, lost = 0;
  for (std::size_t i = 0; i < agents_.size(); ++i) {
    const Agent& a = agents_[i];
    const char* state = a.state == State::alive  ? "alive"
                        : a.state == State::lost ? "lost"
                                                 : "waiting";
    alive += a.state == State::alive ? 1 : 0;
    lost += a.state == State::lost ? 1 : 0;
    agents.push_back({{"id", i},
                      {"state", state},
                      {"x", rounded(a.q.x(), kPosition)},
                      {"y", rounded(a.q.y(), kPosition)},
                      {"informed", a.informed},
                      {"lost_at", a.lost_at >= 0 ? json(a.lost_at) : json(nullptr)}});
  }
  j["agents"] = std::move(agents);
  j["alive"] = alive;
  j["lost"] = lost;
  if (have_leader_) {
    j["leader"] = {{"x", rounded(leader_.q.x(), kPosition)},
                   {"y", rounded(leader_.q.y(), kPosition)},
                   {"progress", rounded(leader_.progress, 1e6)},
                   {"informed", leader_.informed}};
  } else {
    j["leader"] = nullptr;
  }
  json path = json::array();
  for (const auto& w : path_)
    path.push_back({rounded(w.x(), kPosition), rounded(w.y(), kPosition)});
  j["path"] = std::move(path);
  j["comm_range"] = comm_range_;
  j["sensing_range"] = sensing_range_;

  json hs = json::array(), hr = json::array(), hc = json::array(), hz = json::array();
  for (const auto& h : history_) {
    hs.push_back(h.step);
    hr.push_back(number_or_null(rounded(h.rmse, 1e6)));
    hc.push_back(rounded(h.coverage, 1e6));
    hz.push_back(number_or_null(rounded(h.centralized_rmse, 1e6)));
  }
  if (have_leader_ && (history_.empty() || history_.back().step != row_.step)) {
    hs.push_back(row_.step);  // the latest step, so the chart reaches the counter
    hr.push_back(number_or_null(rounded(row_.rmse, 1e6)));
    hc.push_back(rounded(row_.coverage, 1e6));
    hz.push_back(number_or_null(rounded(row_.centralized_rmse, 1e6)));
  }
  j["history"] = {{"step", std::move(hs)},
                  {"rmse", std::move(hr)},
                  {"coverage", std::move(hc)},
                  {"centralized_rmse", std::move(hz)}};
  return j;
}

}  // namespace flockmap::monitor
