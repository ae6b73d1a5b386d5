#include "flockmap/monitor/checkpoint.hpp"

#include <cmath>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string>
#include <system_error>

#include <nlohmann/json.hpp>

namespace flockmap::monitor {

namespace {

constexpr int kFormat = 2;  // 2: gaps
constexpr const char* kFile = "checkpoint.json";

// JSON has no NaN: null stands for it. Finite doubles are written with the fewest digits that
// read back as the same double, so a checkpoint restores every bit.
nlohmann::json number(double x) { return std::isnan(x) ? nlohmann::json(nullptr) : nlohmann::json(x); }
double number(const nlohmann::json& j) {
  return j.is_null() ? std::numeric_limits<double>::quiet_NaN() : j.get<double>();
}
nlohmann::json numbers(const std::vector<double>& v) {
  nlohmann::json a = nlohmann::json::array();
  for (double x : v) a.push_back(number(x));
  return a;
}
std::vector<double> numbers(const nlohmann::json& j) {
  std::vector<double> v;
  v.reserve(j.size());
  for (const auto& x : j) v.push_back(number(x));
  return v;
}

nlohmann::json to_json(const Checkpoint& c) {
  const MonitorState& n = c.node;
  nlohmann::json maps = nlohmann::json::array();
  for (const core::AgentMap& m : n.agent_maps) {
    nlohmann::json cells = nlohmann::json::array();
    for (const core::CellEstimate& e : m.cells) {
      cells.push_back({e.cell, number(e.estimate), number(e.confidence)});
    }
    maps.push_back({{"agent", m.agent}, {"cells", cells}});
  }
  nlohmann::json changes = nlohmann::json::array();
  for (const protocol::ViewChange& v : c.membership) changes.push_back({v.agent, v.join, v.effective});
  nlohmann::json gaps = nlohmann::json::array();
  for (const Gap& g : c.gaps) gaps.push_back({g.agent, g.first, g.last, g.samples});
  nlohmann::json informed = nlohmann::json::array();
  for (const auto& [step, ids] : c.informed_changes) informed.push_back({{"step", step}, {"informed", ids}});
  return {
      {"format", kFormat},
      {"step", c.step},
      {"cells", n.centralized_sums.size()},
      {"centralized_sums", numbers(n.centralized_sums)},
      {"centralized_information", numbers(n.centralized_information)},
      {"agent_maps", maps},
      {"errors", {number(n.errors.rmse), number(n.errors.max_abs_error), number(n.errors.coverage),
                  n.errors.known}},
      {"centralized_rmse", number(n.centralized_rmse)},
      {"steps", n.steps},
      {"connected_steps", n.connected_steps},
      {"tracking_steps", n.tracking_steps},
      {"neighbour_sum", number(n.neighbour_sum)},
      {"tracking_sum", number(n.tracking_sum)},
      {"tracking_max", number(n.tracking_max)},
      {"tracking_started", n.tracking_started},
      {"membership", changes},
      {"late", c.late},
      {"gaps", gaps},
      {"informed_changes", informed},
      {"files", {c.files.trajectories, c.files.series}},
      {"wall_seconds", c.wall_seconds},
      {"resumed_at", c.resumed_at},
  };
}

Checkpoint from_json(const nlohmann::json& j, const core::Grid& grid, int capacity) {
  if (j.at("format").get<int>() != kFormat) {
    throw std::runtime_error("format " + j.at("format").dump() + ", this monitor reads " +
                             std::to_string(kFormat));
  }
  Checkpoint c;
  MonitorState& n = c.node;
  c.step = j.at("step").get<core::Step>();
  n.centralized_sums = numbers(j.at("centralized_sums"));
  n.centralized_information = numbers(j.at("centralized_information"));
  const auto cells = static_cast<std::size_t>(grid.size());
  if (n.centralized_sums.size() != cells || n.centralized_information.size() != cells) {
    throw std::runtime_error("it is of a grid of " + std::to_string(n.centralized_sums.size()) +
                             " cells, this scenario's has " + std::to_string(cells));
  }
  for (const auto& m : j.at("agent_maps")) {
    core::AgentMap map;
    map.agent = m.at("agent").get<core::AgentId>();
    if (map.agent < 0 || map.agent >= capacity) {
      throw std::runtime_error("agent " + std::to_string(map.agent) + " is beyond the capacity");
    }
    for (const auto& e : m.at("cells")) {
      core::CellEstimate ce{e.at(0).get<core::CellId>(), number(e.at(1)), number(e.at(2))};
      if (ce.cell < 0 || ce.cell >= grid.size()) {
        throw std::runtime_error("cell " + std::to_string(ce.cell) + " is outside the grid");
      }
      if (!map.cells.empty() && ce.cell <= map.cells.back().cell) {
        throw std::runtime_error("agent " + std::to_string(map.agent) + "'s cells are not sorted");
      }
      map.cells.push_back(ce);
    }
    n.agent_maps.push_back(std::move(map));
  }
  const auto& e = j.at("errors");
  n.errors = {number(e.at(0)), number(e.at(1)), number(e.at(2)), e.at(3).get<int>()};
  n.centralized_rmse = number(j.at("centralized_rmse"));
  n.steps = j.at("steps").get<core::Step>();
  n.connected_steps = j.at("connected_steps").get<core::Step>();
  n.tracking_steps = j.at("tracking_steps").get<core::Step>();
  n.neighbour_sum = number(j.at("neighbour_sum"));
  n.tracking_sum = number(j.at("tracking_sum"));
  n.tracking_max = number(j.at("tracking_max"));
  n.tracking_started = j.at("tracking_started").get<bool>();
  for (const auto& v : j.at("membership")) {
    protocol::ViewChange change{v.at(0).get<core::AgentId>(), v.at(1).get<bool>(),
                                v.at(2).get<core::Step>()};
    if (change.agent < 0 || change.agent >= capacity) {
      throw std::runtime_error("agent " + std::to_string(change.agent) + " is beyond the capacity");
    }
    c.membership.push_back(change);
  }
  c.late = j.at("late").get<std::uint64_t>();
  for (const auto& g : j.at("gaps")) {
    Gap gap{g.at(0).get<core::AgentId>(), g.at(1).get<core::Step>(), g.at(2).get<core::Step>(),
            g.at(3).get<int>()};
    if (gap.agent < 0 || gap.agent >= capacity || gap.first > gap.last || gap.samples < 1) {
      throw std::runtime_error("gap " + g.dump() + " is not one");
    }
    c.gaps.push_back(gap);
  }
  for (const auto& i : j.at("informed_changes")) {
    c.informed_changes.push_back(
        {i.at("step").get<core::Step>(), i.at("informed").get<std::vector<core::AgentId>>()});
  }
  c.files = {j.at("files").at(0).get<std::uintmax_t>(), j.at("files").at(1).get<std::uintmax_t>()};
  c.wall_seconds = j.at("wall_seconds").get<double>();
  c.resumed_at = j.at("resumed_at").get<std::vector<core::Step>>();
  return c;
}

}  // namespace

Checkpoint read_checkpoint(const std::filesystem::path& dir, const core::Grid& grid, int capacity) {
  const auto path = dir / kFile;
  std::ifstream f(path);
  if (!f) {
    throw std::runtime_error(path.string() +
                             ": no checkpoint to resume from (the monitor writes one at its "
                             "first step)");
  }
  try {
    return from_json(nlohmann::json::parse(f), grid, capacity);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(path.string() + ": not a checkpoint: " + e.what());
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(path.string() + ": " + e.what());
  }
}

void write_checkpoint(const std::filesystem::path& dir, const Checkpoint& c) {
  const auto path = dir / kFile;
  const auto tmp = dir / (std::string(kFile) + ".tmp");
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f << to_json(c).dump() << '\n';
    if (!f) throw std::runtime_error(tmp.string() + ": write failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);  // atomic: a reader sees the old one or the new one
  if (ec) throw std::runtime_error(path.string() + ": cannot replace it: " + ec.message());
}

Checkpointer::Checkpointer(const MonitorNode& node, const MonitorRunner& runner,
                           ResultsWriter& writer, const Journal& journal,
                           const protocol::Schedule& schedule, Checkpoint resumed)
    : node_(node),
      runner_(runner),
      writer_(writer),
      journal_(journal),
      schedule_(schedule),
      wall_before_(resumed.wall_seconds),
      resumed_at_(std::move(resumed.resumed_at)) {
  if (resumed.step >= 0) resumed_at_.push_back(resumed.step + 1);
}

double Checkpointer::wall_seconds() const {
  return wall_before_ +
         std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void Checkpointer::on_step(const std::vector<protocol::Pose>& /*poses*/,
                           const protocol::LeaderState& /*leader*/, const SeriesRow& row) {
  if (!schedule_.publishes_estimate(row.step)) return;
  Checkpoint c;
  c.step = row.step;
  c.node = node_.state();
  const auto& history = runner_.membership().history();
  c.membership.assign(history.begin(), history.end());
  c.late = runner_.late();
  c.gaps = runner_.gaps();
  c.informed_changes = journal_.informed_changes();
  c.files = writer_.flush();
  c.wall_seconds = wall_seconds();
  c.resumed_at = resumed_at_;
  write_checkpoint(writer_.dir(), c);
}

}  // namespace flockmap::monitor
