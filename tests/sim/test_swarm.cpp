// The whole reference swarm in one process: the paper scenario end to end, the published
// weight designs against the ratio consensus, and determinism.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "flockmap/scenario/scenario.hpp"
#include "flockmap/sim/swarm.hpp"

namespace fs = std::filesystem;
using namespace flockmap;

namespace {

fs::path temp_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("flockmap-test-swarm-" + name);
  fs::remove_all(p);
  return p;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

scenario::Scenario paper(std::uint64_t seed, core::WeightDesign w = core::WeightDesign::ratio) {
  scenario::Scenario s = scenario::builtin_paper_scenario();
  scenario::Overrides o;
  o.seed = seed;
  o.weights = w;
  scenario::apply_overrides(s, o);
  return s;
}

}  // namespace

TEST_CASE("the paper scenario end to end in one process", "[sim][paper]") {
  const scenario::Scenario s = scenario::builtin_paper_scenario();
  const fs::path dir = temp_dir("paper");
  const sim::SimOutcome out = sim::run_sim(s, dir, {});
  const auto& r = out.summary;
  std::printf(
      "paper: rmse %.5f centralised %.5f (ratio %.5f) max %.4f coverage %.4f tracking "
      "%.4f connected %.4f steps %lld, %.3f s\n",
      r.rmse, r.centralized_rmse, r.rmse / r.centralized_rmse, r.max_abs_error, r.coverage,
      r.tracking_error_mean, r.connected_fraction, static_cast<long long>(r.steps),
      out.wall_seconds);

  CHECK(r.steps == s.total_steps());
  CHECK(r.coverage >= 0.95);
  CHECK(r.rmse <= 1.02 * r.centralized_rmse);
  // The flock stays one connected component for the whole sweep, behind 2 informed agents.
  CHECK(r.connected_fraction == 1.0);
  CHECK(r.tracking_error_mean <= 0.5);

  for (const char* f :
       {"scenario.yaml", "map.csv", "trajectories.csv", "series.csv", "metrics.json"}) {
    CHECK(fs::file_size(dir / f) > 0);
  }
  // map.csv has one row per cell and the header of the foundation issue.
  std::ifstream map(dir / "map.csv");
  std::string line;
  std::getline(map, line);
  CHECK(line == "x,y,truth,estimate,confidence,centralized");
  int rows = 0;
  while (std::getline(map, line)) ++rows;
  CHECK(rows == s.make_grid().size());
  // The resolved scenario reads back as the scenario that ran.
  const scenario::Scenario again = scenario::load_scenario((dir / "scenario.yaml").string());
  auto body = [](const std::string& yaml) { return yaml.substr(yaml.find('\n')); };  // past the
  CHECK(body(scenario::to_yaml(again)) == body(scenario::to_yaml(s)));  // "resolved from" line
  fs::remove_all(dir);
}

TEST_CASE("both published weight designs map worse than the ratio consensus", "[sim][paper]") {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    double rmse[3];
    int i = 0;
    for (auto w : {core::WeightDesign::ratio, core::WeightDesign::wd1, core::WeightDesign::wd2}) {
      sim::InProcessSwarm swarm(paper(seed, w));
      swarm.run();
      rmse[i++] = swarm.monitor().summary().rmse;
    }
    std::printf("seed %llu: rmse ratio %.4f wd1 %.4f wd2 %.4f\n",
                static_cast<unsigned long long>(seed), rmse[0], rmse[1], rmse[2]);
    CHECK(rmse[1] > rmse[0]);
    CHECK(rmse[2] > rmse[0]);
  }
}

TEST_CASE("same seed, same bits; another seed, another map", "[sim][determinism]") {
  const fs::path a = temp_dir("a"), b = temp_dir("b"), c = temp_dir("c");
  sim::run_sim(paper(7), a, {});
  sim::run_sim(paper(7), b, {});
  sim::run_sim(paper(8), c, {});
  CHECK(slurp(a / "map.csv") == slurp(b / "map.csv"));
  CHECK(slurp(a / "trajectories.csv") == slurp(b / "trajectories.csv"));
  CHECK(slurp(a / "series.csv") == slurp(b / "series.csv"));
  CHECK(slurp(a / "map.csv") != slurp(c / "map.csv"));
  for (const auto& d : {a, b, c}) fs::remove_all(d);
}

TEST_CASE("results do not depend on poll order or delivery order", "[sim][determinism]") {
  // A shortened paper run, so that the jittered hub (which delivers samples late and out of
  // order) stays fast; it still holds sensing, consensus and the informed selection.
  scenario::Scenario s = paper(3);
  s.steps = 1000;
  auto global_map = [](sim::InProcessSwarm& swarm) {
    swarm.run();
    return swarm.monitor().global_map().estimate;
  };
  sim::InProcessSwarm plain(s);
  const auto reference = global_map(plain);
  int known = 0;
  for (double v : reference) known += std::isnan(v) ? 0 : 1;
  REQUIRE(known > 100);

  sim::InProcessSwarm shuffled(s);
  shuffled.shuffle_poll_order(11);
  sim::InProcessSwarm jittered(s);
  jittered.hub().enable_jitter(12);
  jittered.shuffle_poll_order(13);
  const auto a = global_map(shuffled);
  const auto b = global_map(jittered);
  REQUIRE(a.size() == reference.size());
  for (std::size_t k = 0; k < reference.size(); ++k) {
    // Bit for bit: NaN where unknown in both, the same double elsewhere.
    CHECK((std::isnan(reference[k]) ? std::isnan(a[k]) && std::isnan(b[k])
                                    : a[k] == reference[k] && b[k] == reference[k]));
  }
}

TEST_CASE("the leader's commands reach the informed agents only", "[sim]") {
  scenario::Scenario s = paper(2);
  s.steps = 50;
  sim::InProcessSwarm swarm(s);
  swarm.run();
  const auto& informed = swarm.leader().informed();
  REQUIRE(informed.size() == 2);
  int informed_nodes = 0;
  for (const auto& a : swarm.agents()) {
    const bool chosen = std::find(informed.begin(), informed.end(), a->id()) != informed.end();
    CHECK(a->informed() == chosen);
    informed_nodes += a->informed() ? 1 : 0;
  }
  CHECK(informed_nodes == 2);
  CHECK(swarm.hub().counts().leader_command == 2u * 50u);
  CHECK(swarm.hub().counts().role == 2u);
}
