// Temporal fusion (ALGORITHMS.md sections 6 and 7.5) and the claim of section 7: fully
// converged ratio consensus plus the weighted temporal fusion equals the centralised best
// linear unbiased estimate while the flock stays one connected component of constant size.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "dense_reference.hpp"
#include "flockmap/core/consensus.hpp"
#include "flockmap/core/fusion.hpp"
#include "flockmap/core/grid.hpp"
#include "flockmap/core/measurement.hpp"
#include "flockmap/core/random.hpp"

namespace {

using flockmap::core::CellEstimate;
using flockmap::core::CentralizedFusion;
using flockmap::core::ConsensusParams;
using flockmap::core::ConsensusState;
using flockmap::core::Grid;
using flockmap::core::Measurement;
using flockmap::core::Rng;
using flockmap::core::TemporalFusion;
using flockmap::core::TemporalMode;
using flockmap::core::Vec2;
using flockmap::core::WeightDesign;
using flockmap::test::Adjacency;

constexpr double kPi = 3.14159265358979323846;

bool close_rel(double a, double b, double rel) {
  return std::abs(a - b) <= rel * std::max(std::abs(a), std::abs(b));
}

}  // namespace

TEST_CASE("Temporal mode names", "[fusion]") {
  for (TemporalMode m : {TemporalMode::weighted, TemporalMode::average}) {
    TemporalMode parsed = TemporalMode::weighted;
    REQUIRE(flockmap::core::parse_temporal_mode(flockmap::core::to_string(m), parsed));
    CHECK(parsed == m);
  }
  TemporalMode untouched = TemporalMode::average;
  CHECK_FALSE(flockmap::core::parse_temporal_mode("mean", untouched));
  CHECK(untouched == TemporalMode::average);
}

TEST_CASE("Weighted temporal fusion by hand: (27)-(29) without the off-by-one", "[fusion]") {
  TemporalFusion f(5, TemporalMode::weighted);
  // Step 0: cell 3 gets E = 10 with W = 2; cell 1 gets E = -4 with W = 0.5.
  f.add({{1, -4.0, 0.5}, {3, 10.0, 2.0}});
  CHECK(f.estimate(3) == 10.0);
  CHECK(f.confidence(3) == 2.0);
  // Step 1: cell 3 gets E = 20 with W = 3; cell 1 is not estimated.
  f.add({{3, 20.0, 3.0}});
  // Ebar(1) = (Wbar(0) Ebar(0) + W(1) E(1)) / (Wbar(0) + W(1)) = (2 * 10 + 3 * 20) / 5 = 16.
  // (27) as printed, without Wbar(0), would give (10 + 60) / 5 = 14; dropping W(0) gives 20.
  CHECK(f.estimate(3) == Approx(16.0).epsilon(1e-15));
  CHECK(f.confidence(3) == 5.0);
  // A cell absent from a step keeps its value.
  CHECK(f.estimate(1) == -4.0);
  CHECK(f.confidence(1) == 0.5);
  // Step 2: cell 1 again, E = 2, W = 1.5: (0.5 * -4 + 1.5 * 2) / 2 = 0.5.
  f.add({{1, 2.0, 1.5}});
  CHECK(f.estimate(1) == Approx(0.5).epsilon(1e-15));
  CHECK(f.confidence(1) == 2.0);

  // Cells never estimated are unknown: NaN and zero confidence, never 0.
  for (int k : {0, 2, 4}) {
    CHECK_FALSE(f.known(k));
    CHECK(std::isnan(f.estimate(k)));
    CHECK(f.confidence(k) == 0.0);
  }
  const std::vector<CellEstimate> known = f.known_cells();
  REQUIRE(known.size() == 2);
  CHECK(known[0].cell == 1);
  CHECK(known[0].estimate == Approx(0.5).epsilon(1e-15));
  CHECK(known[0].confidence == 2.0);
  CHECK(known[1].cell == 3);
  CHECK(known[1].estimate == Approx(16.0).epsilon(1e-15));
  CHECK(known[1].confidence == 5.0);
}

TEST_CASE("Average temporal fusion by hand: the plain mean of the estimates", "[fusion]") {
  TemporalFusion f(4, TemporalMode::average);
  f.add({{2, 10.0, 2.0}});
  f.add({{0, 7.0, 1.0}, {2, 20.0, 3.0}});
  f.add({});
  f.add({{2, 3.0, 0.25}});
  // (10 + 20 + 3) / 3 = 11, whatever the weights; the confidence is still Wbar = 5.25.
  CHECK(f.estimate(2) == Approx(11.0).epsilon(1e-15));
  CHECK(f.confidence(2) == 5.25);
  CHECK(f.estimate(0) == 7.0);
  CHECK(f.confidence(0) == 1.0);
  CHECK_FALSE(f.known(1));
  CHECK(std::isnan(f.estimate(1)));
  CHECK(f.confidence(1) == 0.0);
  CHECK(std::isnan(f.estimate(3)));
}

TEST_CASE("Centralised fusion by hand", "[fusion]") {
  CentralizedFusion c(3);
  c.add({{2, 4.0, 0.5}});
  c.add({{0, 1.0, 0.1}, {2, 10.0, 0.25}});
  // (4 / 0.5 + 10 / 0.25) / (1 / 0.5 + 1 / 0.25) = (8 + 40) / 6 = 8.
  CHECK(c.estimate(2) == Approx(8.0).epsilon(1e-15));
  CHECK(c.estimate(0) == Approx(1.0).epsilon(1e-15));
  CHECK(c.known(0));
  CHECK_FALSE(c.known(1));
  CHECK(std::isnan(c.estimate(1)));
}

TEST_CASE("Converged ratio consensus plus weighted fusion equals centralised fusion",
          "[fusion][consensus]") {
  constexpr int kAgents = 5, kSteps = 4, kRounds = 3000;
  const Grid grid(0.0, 5.0, 0.0, 2.0, 0.5);  // 11 x 5 cells
  const int cells = grid.size();
  REQUIRE(cells == 55);
  std::vector<double> truth;
  for (int k = 0; k < cells; ++k) {
    const Vec2 c = grid.centre(k);
    truth.push_back(30.0 + 4.0 * std::sin(c.x()) * std::cos(1.3 * c.y()));
  }
  const std::vector<double> range{1.0, 0.8, 1.0, 0.9, 1.0};
  const double comm_range = 0.75;
  ConsensusParams p;
  p.design = WeightDesign::ratio;
  p.c_v = 0.01;

  // Positions: a pentagon of radius 0.45 whose centre moves by 0.7 per step along x, each agent
  // jittered by up to 0.1 per axis. The jitter seed is the first for which the graph is
  // connected at every step and not complete at some step (so the graph changes).
  std::vector<std::vector<Vec2>> q;
  std::vector<Adjacency> adj;
  std::uint64_t jitter_seed = 0;
  for (std::uint64_t seed = 1;; ++seed) {
    REQUIRE(seed < 1000);
    Rng jitter(seed);
    q.assign(kSteps, {});
    adj.assign(kSteps, {});
    bool ok = true, changes = false;
    for (int t = 0; t < kSteps; ++t) {
      const Vec2 centre(0.8 + 0.7 * t, 1.0);
      for (int i = 0; i < kAgents; ++i) {
        const double a = 2.0 * kPi * i / kAgents;
        const double jx = jitter.uniform(-0.1, 0.1);
        const double jy = jitter.uniform(-0.1, 0.1);
        q[t].push_back(centre + 0.45 * Vec2(std::cos(a), std::sin(a)) + Vec2(jx, jy));
      }
      adj[t] = flockmap::test::neighbour_lists(q[t], comm_range);
      ok = ok && flockmap::test::is_connected(adj[t]);
      for (int i = 0; i < kAgents; ++i) changes = changes || flockmap::test::degree(adj[t], i) < 4;
    }
    if (ok && changes) {
      jitter_seed = seed;
      break;
    }
  }
  std::printf("fusion swarm: jitter seed %llu\n", static_cast<unsigned long long>(jitter_seed));

  std::vector<Rng> noise;
  for (int i = 0; i < kAgents; ++i) noise.emplace_back(flockmap::core::derive_seed(7, i));
  std::vector<TemporalFusion> weighted(kAgents, TemporalFusion(cells, TemporalMode::weighted));
  std::vector<TemporalFusion> average(kAgents, TemporalFusion(cells, TemporalMode::average));
  CentralizedFusion central(cells);
  // The test's own centralised sums, and the per-step estimates for the average check.
  std::vector<double> sum_mv(cells, 0.0), sum_iv(cells, 0.0);
  std::vector<std::vector<double>> est_sum(kAgents, std::vector<double>(cells, 0.0));
  std::vector<std::vector<int>> est_count(kAgents, std::vector<int>(cells, 0));
  std::vector<std::vector<bool>> own(kAgents, std::vector<bool>(cells, false));
  std::vector<std::vector<bool>> seen_at_step(kSteps, std::vector<bool>(cells, false));

  for (int t = 0; t < kSteps; ++t) {
    std::vector<ConsensusState> states;
    for (int i = 0; i < kAgents; ++i) {
      const std::vector<Measurement> meas =
          flockmap::core::measure(grid, truth, q[t][i], range[i], p.c_v, noise[i]);
      central.add(meas);
      for (const auto& m : meas) {
        sum_mv[m.cell] += m.value / m.variance;
        sum_iv[m.cell] += 1.0 / m.variance;
        own[i][m.cell] = true;
        seen_at_step[t][m.cell] = true;
      }
      states.push_back(flockmap::core::consensus_init(meas, range[i], p));
    }
    for (int l = 0; l < kRounds; ++l) {
      states = flockmap::test::sparse_round(states, adj[t], range, p, l);
    }
    for (int i = 0; i < kAgents; ++i) {
      const std::vector<CellEstimate> e = flockmap::core::consensus_result(states[i], p.design);
      // Every cell observed by somebody at step t, and only those, has an estimate.
      std::vector<bool> has(cells, false);
      for (const auto& c : e) has[c.cell] = true;
      CHECK(has == seen_at_step[t]);
      for (const auto& c : e) {
        est_sum[i][c.cell] += c.estimate;
        ++est_count[i][c.cell];
      }
      weighted[i].add(e);
      average[i].add(e);
    }
  }

  // Observed at different steps: the agents move over the field.
  CHECK(seen_at_step.front() != seen_at_step.back());
  int unknown = 0, foreign = 0;
  for (int k = 0; k < cells; ++k) {
    INFO("cell " << k);
    const bool observed = sum_iv[k] > 0.0;
    REQUIRE(central.known(k) == observed);
    if (!observed) {
      ++unknown;
      CHECK(std::isnan(central.estimate(k)));
      for (int i = 0; i < kAgents; ++i) {
        CHECK_FALSE(weighted[i].known(k));
        CHECK(std::isnan(weighted[i].estimate(k)));
        CHECK(weighted[i].confidence(k) == 0.0);
        CHECK_FALSE(average[i].known(k));
        CHECK(std::isnan(average[i].estimate(k)));
      }
      continue;
    }
    const double blue = sum_mv[k] / sum_iv[k];
    CHECK(close_rel(central.estimate(k), blue, 1e-13));
    for (int i = 0; i < kAgents; ++i) {
      INFO("agent " << i << ": fused " << weighted[i].estimate(k) << ", centralised " << blue);
      foreign += own[i][k] ? 0 : 1;
      REQUIRE(weighted[i].known(k));
      CHECK(close_rel(weighted[i].estimate(k), blue, 1e-9));
      // converged b = (1/n) sum_i 1/V_i at every step, so Wbar = (1/n) sum over all steps
      CHECK(close_rel(weighted[i].confidence(k), sum_iv[k] / kAgents, 1e-9));
      REQUIRE(average[i].known(k));
      CHECK(close_rel(average[i].estimate(k), est_sum[i][k] / est_count[i][k], 1e-13));
      CHECK(close_rel(average[i].confidence(k), weighted[i].confidence(k), 1e-15));
    }
  }
  std::printf(
      "fusion swarm: %d cells known, %d unknown, %d (agent, cell) pairs known only "
      "through neighbours\n",
      cells - unknown, unknown, foreign);
  CHECK(unknown > 0);
  CHECK(foreign > 0);
}
