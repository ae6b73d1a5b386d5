// The monitor's checkpoint (what a restarted monitor takes up a run from): it restores every
// bit of what the monitor had accumulated, and a checkpoint that is not one of this run is
// refused with a message that says what is wrong.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "flockmap/monitor/checkpoint.hpp"
#include "flockmap/scenario/scenario.hpp"
#include "flockmap/sim/swarm.hpp"

using namespace flockmap;

namespace {

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

struct TempDir {
  std::filesystem::path path;
  TempDir() {
    char name[] = "/tmp/flockmap-checkpoint-XXXXXX";
    REQUIRE(mkdtemp(name) != nullptr);
    path = name;
  }
  ~TempDir() { std::filesystem::remove_all(path); }
};

}  // namespace

TEST_CASE("a checkpoint restores every bit of the monitor's state", "[monitor][checkpoint]") {
  const scenario::Scenario s = scenario::builtin_paper_scenario();
  sim::InProcessSwarm swarm(s);
  swarm.run_until(600);  // mid-run: a centralised baseline, maps, tracking under way
  const monitor::MonitorNode& live = swarm.monitor();
  monitor::Checkpoint c;
  c.step = 599;
  c.node = live.state();
  c.membership = {{3, false, 200}, {3, true, 260}};
  c.late = 2;
  c.gaps = {{2, 590, 599, 11}, {5, 10, 10, 1}};
  c.informed_changes = {{0, {1, 4}}, {250, {1, 5}}};
  c.files = {12345, 678};
  c.wall_seconds = 1.5;
  c.resumed_at = {300};
  TempDir dir;
  monitor::write_checkpoint(dir.path, c);
  const core::Grid grid = s.make_grid();
  const monitor::Checkpoint back = monitor::read_checkpoint(dir.path, grid, 7);

  CHECK(back.step == 599);
  CHECK(same_bits(back.node.centralized_sums, c.node.centralized_sums));
  CHECK(same_bits(back.node.centralized_information, c.node.centralized_information));
  REQUIRE(back.node.agent_maps.size() == c.node.agent_maps.size());
  for (std::size_t i = 0; i < c.node.agent_maps.size(); ++i) {
    const auto& a = c.node.agent_maps[i].cells;
    const auto& b = back.node.agent_maps[i].cells;
    REQUIRE(a.size() == b.size());
    for (std::size_t k = 0; k < a.size(); ++k) {
      CHECK(a[k].cell == b[k].cell);
      CHECK(same_bits(a[k].estimate, b[k].estimate));
      CHECK(same_bits(a[k].confidence, b[k].confidence));
    }
  }
  CHECK(same_bits(back.node.neighbour_sum, c.node.neighbour_sum));
  CHECK(same_bits(back.node.tracking_sum, c.node.tracking_sum));
  CHECK(same_bits(back.node.tracking_max, c.node.tracking_max));
  CHECK(same_bits(back.node.centralized_rmse, c.node.centralized_rmse));
  CHECK(back.membership == c.membership);
  CHECK(back.late == 2);
  REQUIRE(back.gaps.size() == 2);
  CHECK(back.gaps[0].agent == 2);
  CHECK(back.gaps[0].first == 590);
  CHECK(back.gaps[0].last == 599);
  CHECK(back.gaps[0].samples == 11);
  CHECK(back.gaps[1].agent == 5);
  CHECK(back.informed_changes == c.informed_changes);
  CHECK(back.files.trajectories == 12345);
  CHECK(back.files.series == 678);
  CHECK(back.resumed_at == std::vector<core::Step>{300});

  // A node restored from it is the node it was taken from: same map, same summary.
  monitor::MonitorNode restored(grid, grid.sample(*s.make_field()), s.agents.comm_range);
  restored.restore(back.node);
  CHECK(same_bits(restored.global_map().estimate, live.global_map().estimate));
  CHECK(same_bits(restored.global_map().confidence, live.global_map().confidence));
  CHECK(same_bits(restored.centralized_estimate(), live.centralized_estimate()));
  const auto a = restored.summary(), b = live.summary();
  CHECK(a.steps == b.steps);
  CHECK(same_bits(a.rmse, b.rmse));
  CHECK(same_bits(a.tracking_error_mean, b.tracking_error_mean));
  CHECK(same_bits(a.connected_fraction, b.connected_fraction));
  CHECK(same_bits(a.mean_neighbours, b.mean_neighbours));
}

TEST_CASE("a checkpoint that is not this run's is refused, saying why", "[monitor][checkpoint]") {
  const scenario::Scenario s = scenario::builtin_paper_scenario();
  const core::Grid grid = s.make_grid();
  TempDir dir;
  auto refused = [&](const std::string& why) {
    try {
      monitor::read_checkpoint(dir.path, grid, 7);
    } catch (const std::runtime_error& e) {
      INFO(e.what());
      CHECK(std::string(e.what()).find(why) != std::string::npos);
      CHECK(std::string(e.what()).find("checkpoint.json") != std::string::npos);
      return;
    }
    FAIL("accepted");
  };
  refused("no checkpoint to resume from");
  {
    std::ofstream(dir.path / "checkpoint.json") << "{\"format\": 1, \"step\": ";
  }
  refused("not a checkpoint");

  monitor::Checkpoint c;
  c.step = 9;
  c.node.centralized_sums.assign(10, 0.0);  // another grid
  c.node.centralized_information.assign(10, 0.0);
  monitor::write_checkpoint(dir.path, c);
  refused("grid of 10 cells");

  c.node.centralized_sums.assign(static_cast<std::size_t>(grid.size()), 0.0);
  c.node.centralized_information.assign(static_cast<std::size_t>(grid.size()), 0.0);
  c.node.agent_maps = {core::AgentMap{2, {{grid.size(), 1.0, 1.0}}}};
  monitor::write_checkpoint(dir.path, c);
  refused("outside the grid");

  c.node.agent_maps = {core::AgentMap{9, {}}};
  monitor::write_checkpoint(dir.path, c);
  refused("beyond the capacity");

  c.node.agent_maps.clear();
  c.gaps = {{2, 20, 10, 1}};  // ends before it starts
  monitor::write_checkpoint(dir.path, c);
  refused("is not one");
}
