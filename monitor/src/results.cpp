#include "flockmap/monitor/results.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>
#include <system_error>

#include <fmt/format.h>

namespace flockmap::monitor {

void append_number(std::string& out, double x) {
  if (std::isnan(x)) {
    out += "nan";
  } else {
    fmt::format_to(std::back_inserter(out), "{}", x);
  }
}

namespace {
nlohmann::json number_or_null(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
}
}  // namespace

ResultsWriter::ResultsWriter(std::filesystem::path dir, const scenario::Scenario& scenario)
    : dir_(std::move(dir)) {
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec)
    throw std::runtime_error(dir_.string() + ": cannot create the results folder: " + ec.message());
  {
    std::ofstream f = open("scenario.yaml");
    f << scenario::to_yaml(scenario);
    if (!f) throw std::runtime_error((dir_ / "scenario.yaml").string() + ": write failed");
  }
  const std::string trajectories_header = "step,agent,x,y,vx,vy,informed,target_x,target_y\n";
  const std::string series_header =
      "step,rmse,coverage,centralized_rmse,tracking_error,mean_neighbours,components,members\n";
  trajectories_ = open("trajectories.csv");
  trajectories_ << trajectories_header;
  series_ = open("series.csv");
  series_ << series_header;
  written_ = {trajectories_header.size(), series_header.size()};
}

ResultsWriter::ResultsWriter(std::filesystem::path dir, Offsets at) : dir_(std::move(dir)) {
  trajectories_ = reopen("trajectories.csv", at.trajectories);
  series_ = reopen("series.csv", at.series);
  written_ = at;
}

std::ofstream ResultsWriter::reopen(const std::string& name, std::uintmax_t size) {
  const auto path = dir_ / name;
  std::error_code ec;
  const auto now = std::filesystem::file_size(path, ec);
  if (ec) throw std::runtime_error(path.string() + ": cannot resume it: " + ec.message());
  if (now < size) {
    throw std::runtime_error(path.string() + ": cannot resume it: it holds " + std::to_string(now) +
                             " bytes, the checkpoint says " + std::to_string(size));
  }
  std::filesystem::resize_file(path, size, ec);
  if (ec) throw std::runtime_error(path.string() + ": cannot cut it back: " + ec.message());
  std::ofstream f(path, std::ios::binary | std::ios::app);
  if (!f) throw std::runtime_error(path.string() + ": cannot open for writing");
  return f;
}

ResultsWriter::Offsets ResultsWriter::flush() {
  trajectories_.flush();
  series_.flush();
  if (!trajectories_ || !series_) {
    throw std::runtime_error(dir_.string() + ": writing the per-step files failed");
  }
  return written_;
}

std::ofstream ResultsWriter::open(const std::string& name) {
  std::ofstream f(dir_ / name, std::ios::binary | std::ios::trunc);
  if (!f) throw std::runtime_error((dir_ / name).string() + ": cannot open for writing");
  return f;
}

void ResultsWriter::on_step(const std::vector<protocol::Pose>& poses,
                            const protocol::LeaderState& leader, const SeriesRow& row) {
  buffer_.clear();
  for (const auto& p : poses) {
    const bool informed =
        std::binary_search(leader.informed.begin(), leader.informed.end(), p.agent);
    fmt::format_to(std::back_inserter(buffer_), "{},{},", row.step, p.agent);
    for (double v : {p.q.x(), p.q.y(), p.p.x(), p.p.y()}) {
      append_number(buffer_, v);
      buffer_ += ',';
    }
    buffer_ += informed ? "1," : "0,";
    append_number(buffer_, leader.q.x());
    buffer_ += ',';
    append_number(buffer_, leader.q.y());
    buffer_ += '\n';
  }
  trajectories_ << buffer_;
  written_.trajectories += buffer_.size();

  buffer_.clear();
  fmt::format_to(std::back_inserter(buffer_), "{},", row.step);
  for (double v :
       {row.rmse, row.coverage, row.centralized_rmse, row.tracking_error, row.mean_neighbours}) {
    append_number(buffer_, v);
    buffer_ += ',';
  }
  fmt::format_to(std::back_inserter(buffer_), "{},{}\n", row.components, row.members);
  series_ << buffer_;
  written_.series += buffer_.size();
}

void ResultsWriter::write_map(const MonitorNode& node) {
  std::ofstream f = open("map.csv");
  const auto& grid = node.grid();
  const auto& map = node.global_map();
  const auto central = node.centralized_estimate();
  std::string s = "x,y,truth,estimate,confidence,centralized\n";
  for (core::CellId k = 0; k < grid.size(); ++k) {
    const auto i = static_cast<std::size_t>(k);
    const core::Vec2 c = grid.centre(k);
    for (double v : {c.x(), c.y(), node.truth()[i], map.estimate[i]}) {
      append_number(s, v);
      s += ',';
    }
    append_number(s, map.source[i] < 0 ? std::nan("") : map.confidence[i]);
    s += ',';
    append_number(s, central[i]);
    s += '\n';
  }
  f << s;
  if (!f) throw std::runtime_error((dir_ / "map.csv").string() + ": write failed");
}

void ResultsWriter::write_metrics(const nlohmann::json& metrics) {
  std::ofstream f = open("metrics.json");
  f << metrics.dump(2) << '\n';
  if (!f) throw std::runtime_error((dir_ / "metrics.json").string() + ": write failed");
}

void ResultsWriter::close() {
  trajectories_.close();
  series_.close();
  if (trajectories_.fail() || series_.fail()) {
    throw std::runtime_error(dir_.string() + ": writing the per-step files failed");
  }
}

nlohmann::json membership_json(const std::set<protocol::ViewChange>& history,
                               const protocol::Schedule& schedule,
                               const std::map<core::AgentId, std::string>& reasons) {
  nlohmann::json lost = nlohmann::json::array();
  nlohmann::json joined = nlohmann::json::array();
  std::set<core::AgentId> in;  // replayed: a second leave of an agent already out is no loss
  for (core::AgentId a = 0; a < schedule.agents; ++a) in.insert(a);
  for (const protocol::ViewChange& change : history) {
    if (change.effective >= schedule.steps) continue;  // agreed, but the run ended first
    if (change.join ? !in.insert(change.agent).second : in.erase(change.agent) == 0) continue;
    if (change.join) {
      joined.push_back({{"agent", change.agent}, {"step", change.effective}});
      continue;
    }
    const auto why = reasons.find(change.agent);
    lost.push_back({{"agent", change.agent},
                    {"reason", why != reasons.end()
                                   ? why->second
                                   : std::string("its peers stopped hearing it, and the swarm "
                                                 "agreed that it had left")},
                    {"step", change.effective}});
  }
  const std::size_t drops = lost.size();
  return {{"lost_agents", lost}, {"joined_agents", joined}, {"drops", drops}};
}

nlohmann::json informed_json(const std::vector<Journal::InformedChange>& changes) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& [step, ids] : changes) out.push_back({{"step", step}, {"informed", ids}});
  return out;
}

nlohmann::json gaps_json(const std::vector<Gap>& gaps) {
  nlohmann::json out = nlohmann::json::array();
  for (const Gap& g : gaps) {
    out.push_back({{"agent", g.agent}, {"first_step", g.first}, {"last_step", g.last},
                   {"samples", g.samples}});
  }
  return out;
}

std::string describe_gaps(const std::vector<Gap>& gaps) {
  std::string what;
  for (const Gap& g : gaps) {
    what += (what.empty() ? "" : "; ") + ("agent " + std::to_string(g.agent) + " at step" +
                                          (g.first == g.last ? " " + std::to_string(g.first)
                                                             : "s " + std::to_string(g.first) +
                                                                   "-" + std::to_string(g.last)));
  }
  return "the monitor went on without samples that never came, of agents that the swarm did "
         "not agree had left (" +
         what + "); the map and the centralised baseline lack them";
}

nlohmann::json cells_by_agent(const core::GlobalMap& map) {
  std::map<core::AgentId, int> count;
  for (core::AgentId a : map.source) {
    if (a >= 0) ++count[a];
  }
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [a, n] : count) out[std::to_string(a)] = n;
  return out;
}

nlohmann::json metrics_json(const scenario::Scenario& s, const RunSummary& r) {
  nlohmann::json j;
  j["scenario"] = s.name;
  j["seed"] = s.seed;
  j["agents"] = s.agents.count;
  j["informed"] = s.agents.informed;
  j["steps"] = r.steps;
  j["weights"] = std::string(core::to_string(s.consensus.design));
  j["temporal"] = std::string(core::to_string(s.temporal));
  j["consensus_iterations"] = s.consensus_iterations;
  j["rmse"] = number_or_null(r.rmse);
  j["max_abs_error"] = number_or_null(r.max_abs_error);
  j["coverage"] = number_or_null(r.coverage);
  j["centralized_rmse"] = number_or_null(r.centralized_rmse);
  j["tracking_error_mean"] = number_or_null(r.tracking_error_mean);
  j["tracking_error_max"] = number_or_null(r.tracking_error_max);
  j["connected_fraction"] = number_or_null(r.connected_fraction);
  j["mean_neighbours"] = number_or_null(r.mean_neighbours);
  return j;
}

}  // namespace flockmap::monitor
