// Consensus filters 1 and 2 (ALGORITHMS.md sections 4, 5, 7 and 10): the paper's one-cell
// experiments, the limits of every weight design derived here, and the sparse state checked
// bit for bit against the dense iteration of dense_reference.hpp.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <catch2/catch.hpp>

#include "dense_reference.hpp"
#include "flockmap/core/consensus.hpp"
#include "flockmap/core/random.hpp"

namespace {

using flockmap::core::CellState;
using flockmap::core::ConsensusParams;
using flockmap::core::ConsensusState;
using flockmap::core::Measurement;
using flockmap::core::Rng;
using flockmap::core::Vec2;
using flockmap::core::WeightDesign;
using flockmap::test::Adjacency;
using flockmap::test::DenseProblem;
using flockmap::test::DenseState;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

ConsensusParams params_for(WeightDesign d) {
  ConsensusParams p;
  p.design = d;
  p.c_v = 0.01;
  p.f_w1 = 0.9;
  p.f_w2 = 0.9;
  return p;
}

/// Equal as doubles up to the sign of zero, compared as bits.
bool same_bits(double a, double b) {
  a += 0.0;
  b += 0.0;
  return std::memcmp(&a, &b, sizeof a) == 0;
}

// ---------------------------------------------------------------------------------------------
// The paper's one-cell setup (section 10).

struct PaperSetup {
  std::uint64_t seed = 0;
  double r = 0.0;
  std::vector<Vec2> q;
  Adjacency adj;
  int low = -1;            ///< the node with exactly 4 neighbours
  std::vector<double> v;   ///< V_i
  std::vector<double> m;   ///< m_i = F + N(0, V_i)
  std::vector<double> y0;  ///< filter 2: F + N(0, 1)
  std::vector<double> range;
};

constexpr int kNodes = 10;
constexpr double kF = 50.0;
constexpr double kCv = 0.01;
constexpr double kRs = 1.6;

/// Searches seeds 1, 2, ... and, per seed, every range between consecutive distinct pair
/// distances (midpoints, so no pair sits on the boundary) for the first graph in which exactly
/// one node has exactly 4 neighbours and every other node has at least 7.
PaperSetup make_paper_setup() {
  for (std::uint64_t seed = 1; seed < 100000; ++seed) {
    Rng rng(seed);
    std::vector<Vec2> q;
    for (int i = 0; i < kNodes; ++i) {
      const double x = rng.uniform(0.0, 0.9);
      const double y = rng.uniform(0.0, 0.9);
      q.emplace_back(x, y);
    }
    std::vector<double> dist;
    for (int i = 0; i < kNodes; ++i) {
      for (int j = i + 1; j < kNodes; ++j) dist.push_back((q[i] - q[j]).norm());
    }
    std::sort(dist.begin(), dist.end());
    for (std::size_t k = 0; k + 1 < dist.size(); ++k) {
      if (!(dist[k + 1] > dist[k])) continue;
      const double r = 0.5 * (dist[k] + dist[k + 1]);
      Adjacency adj = flockmap::test::neighbour_lists(q, r);
      int fours = 0, low = -1;
      bool ok = true;
      for (int i = 0; i < kNodes; ++i) {
        const int d = flockmap::test::degree(adj, i);
        if (d == 4) {
          ++fours;
          low = i;
        } else if (d < 7) {
          ok = false;
        }
      }
      if (!ok || fours != 1) continue;

      PaperSetup s;
      s.seed = seed;
      s.r = r;
      s.q = q;
      s.adj = adj;
      s.low = low;
      Vec2 mean = Vec2::Zero();
      for (const auto& p : q) mean += p;
      mean /= kNodes;
      Rng noise(flockmap::core::derive_seed(seed, 1));
      Rng noise2(flockmap::core::derive_seed(seed, 2));
      for (int i = 0; i < kNodes; ++i) {
        const double v = ((q[i] - mean).squaredNorm() + kCv) / (kRs * kRs);
        s.v.push_back(v);
        s.m.push_back(kF + std::sqrt(v) * noise.normal());
        s.y0.push_back(kF + noise2.normal());
        s.range.push_back(kRs);
      }
      return s;
    }
  }
  FAIL("no seed gives the paper's graph");
  return {};
}

const PaperSetup& paper_setup() {
  static const PaperSetup s = [] {
    PaperSetup p = make_paper_setup();
    std::string degrees;
    for (int i = 0; i < kNodes; ++i) {
      degrees += std::to_string(flockmap::test::degree(p.adj, i)) + (i + 1 < kNodes ? " " : "");
    }
    std::printf("paper graph: seed %llu, r = %.17g, degrees [%s], node %d has 4 neighbours\n",
                static_cast<unsigned long long>(p.seed), p.r, degrees.c_str(), p.low);
    return p;
  }();
  return s;
}

/// One-cell initial states through consensus_init; `observes[i]` false: no measurement.
std::vector<ConsensusState> one_cell_states(const PaperSetup& s, const ConsensusParams& p,
                                            const std::vector<bool>& observes) {
  std::vector<ConsensusState> out;
  for (int i = 0; i < kNodes; ++i) {
    std::vector<Measurement> meas;
    if (observes[static_cast<std::size_t>(i)]) meas.push_back({0, s.m[i], s.v[i]});
    out.push_back(flockmap::core::consensus_init(meas, kRs, p));
  }
  return out;
}

/// What node i currently reports: x / y for the ratio consensus, x otherwise (NaN: no cell,
/// or anything but the one cell).
double reading(const ConsensusState& st, WeightDesign d) {
  if (st.size() != 1 || st[0].cell != 0) return kNaN;  // fails every comparison
  return d == WeightDesign::ratio ? st[0].x / st[0].y : st[0].x;
}

/// trace[l][i]: node i's reading (or its y when `confidence`) after l rounds, l = 0 .. rounds.
std::vector<std::vector<double>> run_trace(std::vector<ConsensusState> states, const PaperSetup& s,
                                           const ConsensusParams& p, int rounds,
                                           bool confidence = false) {
  std::vector<std::vector<double>> trace;
  auto record = [&] {
    std::vector<double> row;
    for (const auto& st : states) {
      row.push_back(confidence ? (st.empty() ? kNaN : st[0].y) : reading(st, p.design));
    }
    trace.push_back(row);
  };
  record();
  for (int l = 0; l < rounds; ++l) {
    states = flockmap::test::sparse_round(states, s.adj, s.range, p, l);
    record();
  }
  return trace;
}

/// The number of iterations after which every node stays within tol of `limit` for the rest
/// of the trace; -1 if even the last row is not within tol.
int iterations_to_agree(const std::vector<std::vector<double>>& trace, double limit, double tol) {
  int count = -1;
  for (int l = static_cast<int>(trace.size()) - 1; l >= 0; --l) {
    bool ok = true;
    for (double x : trace[static_cast<std::size_t>(l)]) ok = ok && std::abs(x - limit) <= tol;
    if (!ok) break;
    count = l;
  }
  return count;
}

double max_deviation(const std::vector<double>& row, double limit) {
  double e = 0.0;
  for (double x : row) e = std::max(e, std::isnan(x) ? INFINITY : std::abs(x - limit));
  return e;
}

/// Normalised (sum 1) left Perron vector of a row-stochastic matrix, from the eigen-
/// decomposition of W^T: the eigenvector of the eigenvalue 1.
Eigen::VectorXd left_perron(const Eigen::MatrixXd& w) {
  Eigen::EigenSolver<Eigen::MatrixXd> es(w.transpose());
  Eigen::Index best = 0;
  for (Eigen::Index k = 1; k < es.eigenvalues().size(); ++k) {
    if (es.eigenvalues()(k).real() > es.eigenvalues()(best).real()) best = k;
  }
  REQUIRE(std::abs(es.eigenvalues()(best).real() - 1.0) < 1e-12);
  REQUIRE(std::abs(es.eigenvalues()(best).imag()) < 1e-12);
  Eigen::VectorXd pi = es.eigenvectors().col(best).real();
  pi /= pi.sum();
  return pi;
}

/// wd2's pi on an undirected graph: pi_i proportional to |N_i| / (1 - w_ii).
Eigen::VectorXd perron_by_degree(const Eigen::MatrixXd& w, const Adjacency& adj) {
  Eigen::VectorXd pi(w.rows());
  for (Eigen::Index i = 0; i < w.rows(); ++i) {
    pi(i) = flockmap::test::degree(adj, static_cast<int>(i)) / (1.0 - w(i, i));
  }
  return pi / pi.sum();
}

Eigen::VectorXd as_vector(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

}  // namespace

TEST_CASE("Weight constants and design names", "[consensus]") {
  ConsensusParams p = params_for(WeightDesign::wd1);
  // c_w1 = 0.9 (0.01 / 1.6^2 + 0.01 / 1^2) / max(3, 5) = 0.9 * 0.01390625 / 5 = 0.00250312500
  CHECK(flockmap::core::wd1_edge_constant(p, 1.6, 1.0, 3, 5) == Approx(0.002503125).epsilon(1e-14));
  CHECK(flockmap::core::wd1_edge_constant(p, 1.0, 1.6, 5, 3) ==
        flockmap::core::wd1_edge_constant(p, 1.6, 1.0, 3, 5));
  // c_w2 = 0.9 * 0.01 / 1.6^2 = 0.003515625; V_max = 1 + 0.01 / 2.56 = 1.00390625
  CHECK(flockmap::core::wd2_node_constant(p, 1.6) == Approx(0.003515625).epsilon(1e-14));
  CHECK(flockmap::core::wd1_nonobserver_variance(p, 1.6) == Approx(1.00390625).epsilon(1e-15));
  // M_ij = 1 / (1 + max(2, 7)) = 1/8
  CHECK(flockmap::core::metropolis_weight(2, 7) == 0.125);
  CHECK(flockmap::core::metropolis_weight(7, 2) == 0.125);

  for (WeightDesign d : {WeightDesign::ratio, WeightDesign::wd1, WeightDesign::wd2}) {
    WeightDesign parsed = WeightDesign::ratio;
    REQUIRE(flockmap::core::parse_weight_design(flockmap::core::to_string(d), parsed));
    CHECK(parsed == d);
  }
  WeightDesign untouched = WeightDesign::wd2;
  CHECK_FALSE(flockmap::core::parse_weight_design("Ratio", untouched));
  CHECK_FALSE(flockmap::core::parse_weight_design("", untouched));
  CHECK(untouched == WeightDesign::wd2);
}

TEST_CASE("consensus_init gives x(0), y(0) of each design", "[consensus]") {
  const std::vector<Measurement> meas{{2, 7.0, 0.25}, {5, -3.0, 0.5}};
  const double r = 1.6;
  SECTION("ratio: a = m / V, b = 1 / V") {
    const ConsensusState s =
        flockmap::core::consensus_init(meas, r, params_for(WeightDesign::ratio));
    REQUIRE(s.size() == 2);
    CHECK(s[0].cell == 2);
    CHECK(s[0].x == 28.0);
    CHECK(s[0].y == 4.0);
    CHECK(s[0].variance == 0.25);
    CHECK(s[1].cell == 5);
    CHECK(s[1].x == -6.0);
    CHECK(s[1].y == 2.0);
  }
  SECTION("wd1: x = m, y = 0 until round 0") {
    const ConsensusState s = flockmap::core::consensus_init(meas, r, params_for(WeightDesign::wd1));
    REQUIRE(s.size() == 2);
    CHECK(s[0].x == 7.0);
    CHECK(s[0].y == 0.0);
    CHECK(s[1].x == -3.0);
  }
  SECTION("wd2: x = m, y = c_w2 / V") {
    const ConsensusState s = flockmap::core::consensus_init(meas, r, params_for(WeightDesign::wd2));
    REQUIRE(s.size() == 2);
    CHECK(s[0].x == 7.0);
    // c_w2 = 0.9 * 0.01 / 2.56 = 0.003515625; / 0.25 = 0.0140625
    CHECK(s[0].y == Approx(0.0140625).epsilon(1e-14));
    CHECK(s[1].y == Approx(0.00703125).epsilon(1e-14));
  }
}

TEST_CASE("An isolated node keeps its value", "[consensus]") {
  const std::vector<Measurement> meas{{1, 4.0, 0.5}, {3, 6.0, 0.25}};
  for (WeightDesign d : {WeightDesign::ratio, WeightDesign::wd1, WeightDesign::wd2}) {
    INFO("design " << flockmap::core::to_string(d));
    const ConsensusParams p = params_for(d);
    const ConsensusState s0 = flockmap::core::consensus_init(meas, 1.0, p);
    const flockmap::core::NodeView self{0, 0, 1.0, &s0};
    ConsensusState s = flockmap::core::consensus_update(self, {}, p, 0);
    for (int l = 1; l < 5; ++l) {
      const flockmap::core::NodeView v{0, 0, 1.0, &s};
      s = flockmap::core::consensus_update(v, {}, p, l);
    }
    REQUIRE(s.size() == 2);
    for (std::size_t k = 0; k < 2; ++k) {
      CHECK(s[k].cell == s0[k].cell);
      CHECK(s[k].x == s0[k].x);
      CHECK(s[k].variance == s0[k].variance);
      // wd1's y(0) is w_ii = 1 - (empty sum) = 1, set in round 0; the others keep y(0).
      CHECK(s[k].y == (d == WeightDesign::wd1 ? 1.0 : s0[k].y));
    }
  }
}

TEST_CASE("Paper's consensus experiments: iterations to agree", "[consensus][paper]") {
  const PaperSetup& s = paper_setup();
  const std::vector<bool> all(kNodes, true);
  const double tol = 1e-3 * std::abs(kF);
  const int horizon = 3000;

  // Limits, derived: wd1 is doubly stochastic -> plain average of m; wd2 -> pi^T m;
  // filter 2 (Metropolis, doubly stochastic) -> plain average of y(0); ratio -> (8).
  const double mean_m = as_vector(s.m).mean();
  const Eigen::MatrixXd w2 =
      flockmap::test::wd2_matrix(s.adj, s.range, s.v, params_for(WeightDesign::wd2));
  const double perron_m = left_perron(w2).dot(as_vector(s.m));
  const double mean_y0 = as_vector(s.y0).mean();
  double num = 0.0, den = 0.0;
  for (int i = 0; i < kNodes; ++i) {
    num += s.m[i] / s.v[i];
    den += 1.0 / s.v[i];
  }
  const double e8 = num / den;

  const auto trace1 = run_trace(one_cell_states(s, params_for(WeightDesign::wd1), all), s,
                                params_for(WeightDesign::wd1), horizon);
  const auto trace2 = run_trace(one_cell_states(s, params_for(WeightDesign::wd2), all), s,
                                params_for(WeightDesign::wd2), horizon);
  const auto trace_r = run_trace(one_cell_states(s, params_for(WeightDesign::ratio), all), s,
                                 params_for(WeightDesign::ratio), horizon);
  // Filter 2 alone: the ratio design's y is the Metropolis iteration (25)-(26); start it at
  // y(0) = F + N(0, 1).
  std::vector<ConsensusState> f2;
  for (int i = 0; i < kNodes; ++i) f2.push_back({CellState{0, 0.0, s.y0[i], s.v[i]}});
  const auto trace_f2 = run_trace(f2, s, params_for(WeightDesign::ratio), horizon, true);

  const int n1 = iterations_to_agree(trace1, mean_m, tol);
  const int n2 = iterations_to_agree(trace2, perron_m, tol);
  const int nf2 = iterations_to_agree(trace_f2, mean_y0, tol);
  const int nr = iterations_to_agree(trace_r, e8, tol);
  std::printf(
      "paper consensus (tolerance %.3g): weight design 1 agrees after %d iterations, weight "
      "design 2 after %d, filter 2 after %d, ratio consensus after %d "
      "(paper: about 300, 5 and 40)\n",
      tol, n1, n2, nf2, nr);
  INFO("wd1 " << n1 << ", wd2 " << n2 << ", filter 2 " << nf2 << ", ratio " << nr);
  REQUIRE(n2 >= 0);
  REQUIRE(n1 >= 0);
  REQUIRE(nf2 >= 0);
  CHECK(n2 <= 15);
  CHECK(nf2 <= 60);
  CHECK(n1 >= 5 * n2);
  CHECK(n1 >= 1);
}

TEST_CASE("Consensus limits: plain, Perron-weighted and exact weighted averages",
          "[consensus][paper]") {
  const PaperSetup& s = paper_setup();
  const std::vector<bool> all(kNodes, true);
  const int rounds = 20000;

  SECTION("weight design 1: symmetric and row-stochastic, so the plain average of m") {
    const ConsensusParams p = params_for(WeightDesign::wd1);
    const Eigen::MatrixXd w = flockmap::test::wd1_matrix(s.adj, s.range, s.v, p);
    CHECK((w - w.transpose()).cwiseAbs().maxCoeff() == 0.0);
    CHECK((w.rowwise().sum().array() - 1.0).abs().maxCoeff() < 1e-15);
    CHECK(w.minCoeff() >= 0.0);  // every w_ii within the bound (19)
    const double limit = as_vector(s.m).mean();
    const auto trace = run_trace(one_cell_states(s, p, all), s, p, rounds);
    INFO("limit " << limit << ", deviation " << max_deviation(trace.back(), limit));
    CHECK(max_deviation(trace.back(), limit) < 1e-9);
  }

  SECTION("weight design 2: row-stochastic, so pi^T m with pi the left Perron vector") {
    const ConsensusParams p = params_for(WeightDesign::wd2);
    const Eigen::MatrixXd w = flockmap::test::wd2_matrix(s.adj, s.range, s.v, p);
    CHECK((w.rowwise().sum().array() - 1.0).abs().maxCoeff() < 1e-15);
    CHECK(w.minCoeff() >= 0.0);
    const Eigen::VectorXd pi = left_perron(w);
    const Eigen::VectorXd pi_deg = perron_by_degree(w, s.adj);
    CHECK((pi - pi_deg).cwiseAbs().maxCoeff() < 1e-12);
    CHECK((pi.transpose() * w - pi.transpose()).cwiseAbs().maxCoeff() < 1e-14);
    const double limit = pi.dot(as_vector(s.m));
    const auto trace = run_trace(one_cell_states(s, p, all), s, p, 2000);
    INFO("limit " << limit << ", deviation " << max_deviation(trace.back(), limit));
    CHECK(max_deviation(trace.back(), limit) < 1e-9);
  }

  SECTION("ratio consensus: exactly (8), E = sum(m / V) / sum(1 / V)") {
    const ConsensusParams p = params_for(WeightDesign::ratio);
    double num = 0.0, den = 0.0;
    for (int i = 0; i < kNodes; ++i) {
      num += s.m[i] / s.v[i];
      den += 1.0 / s.v[i];
    }
    const double limit = num / den;
    const auto trace = run_trace(one_cell_states(s, p, all), s, p, 2000);
    INFO("limit " << limit << ", deviation " << max_deviation(trace.back(), limit));
    CHECK(max_deviation(trace.back(), limit) < 1e-9);
    // and its confidence is the plain average of 1 / V
    const auto conf = run_trace(one_cell_states(s, p, all), s, p, 2000, true);
    CHECK(max_deviation(conf.back(), den / kNodes) < 1e-9 * den);
  }
}

TEST_CASE("A non-observer biases weight designs 1 and 2 but not the ratio consensus",
          "[consensus][paper]") {
  const PaperSetup& s = paper_setup();
  const int absent = s.low;  // the paper's node with 4 neighbours does not observe the cell
  std::vector<bool> observes(kNodes, true);
  observes[static_cast<std::size_t>(absent)] = false;
  std::vector<double> v_obs = s.v, x0 = s.m;
  v_obs[static_cast<std::size_t>(absent)] = 0.0;
  x0[static_cast<std::size_t>(absent)] = 0.0;  // a non-observer enters (7) with x(0) = 0

  double num = 0.0, den = 0.0, sum_obs = 0.0;
  for (int i = 0; i < kNodes; ++i) {
    if (i == absent) continue;
    num += s.m[i] / s.v[i];
    den += 1.0 / s.v[i];
    sum_obs += s.m[i];
  }
  const double e_obs = num / den;
  std::printf("non-observer node %d: E over the observers = %.12f\n", absent, e_obs);

  SECTION("weight design 1 -> the plain average with the non-observer's 0") {
    const ConsensusParams p = params_for(WeightDesign::wd1);
    // The non-observer gets V_max; the matrix stays symmetric and row-stochastic.
    const Eigen::MatrixXd w = flockmap::test::wd1_matrix(s.adj, s.range, v_obs, p);
    CHECK((w - w.transpose()).cwiseAbs().maxCoeff() == 0.0);
    CHECK((w.rowwise().sum().array() - 1.0).abs().maxCoeff() < 1e-15);
    CHECK(w.minCoeff() >= 0.0);
    const double limit = sum_obs / kNodes;
    const auto trace = run_trace(one_cell_states(s, p, observes), s, p, 20000);
    INFO("limit " << limit << ", deviation " << max_deviation(trace.back(), limit));
    CHECK(max_deviation(trace.back(), limit) < 1e-9);
    // limit - E = (mean_obs - E) - mean_obs / n: the bias is about F / n = 5, while
    // |mean_obs - E| is of the order of the noise (sqrt(V) < 0.5), far below F / (2 n).
    const double margin = std::abs(kF) / (2.0 * kNodes);
    std::printf("wd1 with a non-observer: limit %.12f, |limit - E| = %.6f > margin %.3f\n", limit,
                std::abs(limit - e_obs), margin);
    CHECK(std::abs(limit - e_obs) > margin);
  }

  SECTION("weight design 2 -> pi^T x(0) with pi of the non-observer's row w_ii = 0") {
    const ConsensusParams p = params_for(WeightDesign::wd2);
    const Eigen::MatrixXd w = flockmap::test::wd2_matrix(s.adj, s.range, v_obs, p);
    CHECK(w(absent, absent) == 0.0);
    const Eigen::VectorXd pi = left_perron(w);
    CHECK((pi - perron_by_degree(w, s.adj)).cwiseAbs().maxCoeff() < 1e-12);
    const double limit = pi.dot(as_vector(x0));
    const auto trace = run_trace(one_cell_states(s, p, observes), s, p, 2000);
    INFO("limit " << limit << ", deviation " << max_deviation(trace.back(), limit));
    CHECK(max_deviation(trace.back(), limit) < 1e-9);
    // limit = (1 - pi_k) * (a pi-weighted mean of the observers' m, within noise of F): the
    // bias is about pi_k F; require half of it.
    const double margin = 0.5 * pi(absent) * std::abs(kF);
    std::printf("wd2 with a non-observer: limit %.12f, |limit - E| = %.6f > margin %.3f\n", limit,
                std::abs(limit - e_obs), margin);
    CHECK(std::abs(limit - e_obs) > margin);
  }

  SECTION("ratio consensus -> E over the observers") {
    const ConsensusParams p = params_for(WeightDesign::ratio);
    const auto trace = run_trace(one_cell_states(s, p, observes), s, p, 2000);
    INFO("E " << e_obs << ", deviation " << max_deviation(trace.back(), e_obs));
    CHECK(max_deviation(trace.back(), e_obs) < 1e-9);
  }
}

// ---------------------------------------------------------------------------------------------
// Sparse equals dense.

namespace {

/// 6 agents, 30 cells; a seeded connected graph with unequal degrees and diameter >= 3; each
/// agent measures a random subset of the cells, except agent 5, which measures none; cell 29
/// is measured by nobody.
DenseProblem random_problem(std::uint64_t seed, double c_v) {
  constexpr int n = 6, cells = 30;
  DenseProblem prob;
  prob.range = {1.6, 1.6, 1.0, 0.8, 1.6, 1.2};
  Rng g(flockmap::core::derive_seed(seed, 100));
  for (;;) {
    Adjacency adj(n);
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j) {
        if (g.uniform() < 0.4) {
          adj[static_cast<std::size_t>(i)].push_back(j);
          adj[static_cast<std::size_t>(j)].push_back(i);
        }
      }
    }
    for (auto& a : adj) std::sort(a.begin(), a.end());
    if (!flockmap::test::is_connected(adj)) continue;
    int diameter = 0, dmin = n, dmax = 0;
    for (int i = 0; i < n; ++i) {
      const auto d = flockmap::test::hop_distances(adj, i);
      diameter = std::max(diameter, *std::max_element(d.begin(), d.end()));
      dmin = std::min(dmin, flockmap::test::degree(adj, i));
      dmax = std::max(dmax, flockmap::test::degree(adj, i));
    }
    if (diameter >= 3 && dmax > dmin) {
      prob.adjacency = adj;
      break;
    }
  }
  Rng m(flockmap::core::derive_seed(seed, 200));
  prob.value.assign(n, std::vector<double>(cells, 0.0));
  prob.variance.assign(n, std::vector<double>(cells, 0.0));
  for (int i = 0; i < n - 1; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    const double r = prob.range[ui];
    for (int k = 0; k < cells - 1; ++k) {
      if (m.uniform() < 0.3) {
        const auto uk = static_cast<std::size_t>(k);
        const double dist2 = m.uniform(0.0, r * r);
        prob.variance[ui][uk] = (dist2 + c_v) / (r * r);
        prob.value[ui][uk] = 20.0 + 10.0 * m.uniform(-1.0, 1.0);
      }
    }
  }
  return prob;
}

std::string describe(const Adjacency& adj) {
  std::ostringstream os;
  for (std::size_t i = 0; i < adj.size(); ++i) {
    os << i << ":{";
    for (std::size_t j = 0; j < adj[i].size(); ++j) os << (j ? "," : "") << adj[i][j];
    os << "} ";
  }
  return os.str();
}

}  // namespace

TEST_CASE("Sparse consensus equals the dense iteration bit for bit", "[consensus][sparse]") {
  constexpr int kRounds = 12;
  int compared = 0, out_of_reach = 0;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    for (int variant = 0; variant < 2; ++variant) {
      ConsensusParams base;
      base.c_v = variant == 0 ? 0.01 : 0.05;
      base.f_w1 = variant == 0 ? 0.9 : 0.5;
      base.f_w2 = variant == 0 ? 0.9 : 0.7;
      const DenseProblem prob = random_problem(seed, base.c_v);
      const int n = prob.agents();
      // hops[i][j]; agent i holds cell k after l rounds iff an observer of k is <= l hops away.
      std::vector<std::vector<int>> hops;
      for (int i = 0; i < n; ++i) hops.push_back(flockmap::test::hop_distances(prob.adjacency, i));
      auto reached = [&](int i, int k, int l) {
        for (int j = 0; j < n; ++j) {
          const int h = hops[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
          if (prob.variance[static_cast<std::size_t>(j)][static_cast<std::size_t>(k)] > 0.0 &&
              h >= 0 && h <= l) {
            return true;
          }
        }
        return false;
      };

      for (WeightDesign d : {WeightDesign::ratio, WeightDesign::wd1, WeightDesign::wd2}) {
        ConsensusParams p = base;
        p.design = d;
        INFO("seed " << seed << ", variant " << variant << ", design "
                     << flockmap::core::to_string(d) << ", graph " << describe(prob.adjacency));
        DenseState dense = flockmap::test::dense_init(prob, p);
        std::vector<ConsensusState> sparse;
        for (int i = 0; i < n; ++i) {
          sparse.push_back(flockmap::core::consensus_init(prob.measurements(i), prob.range[i], p));
        }
        int mismatches = 0, presence_errors = 0, order_errors = 0;
        std::string first;
        for (int l = 0; l <= kRounds; ++l) {  // l rounds done
          for (int i = 0; i < n; ++i) {
            const auto ui = static_cast<std::size_t>(i);
            const ConsensusState& st = sparse[ui];
            for (std::size_t c = 1; c < st.size(); ++c)
              order_errors += st[c - 1].cell >= st[c].cell;
            std::size_t pos = 0;
            for (int k = 0; k < prob.cells(); ++k) {
              const auto uk = static_cast<std::size_t>(k);
              const bool present = pos < st.size() && st[pos].cell == k;
              if (present != reached(i, k, l)) ++presence_errors;
              // observed by somebody, but not yet within l hops of agent i
              if (!reached(i, k, l) && reached(i, k, kRounds)) ++out_of_reach;
              const double sx = present ? st[pos].x : 0.0;
              const double sy = present ? st[pos].y : 0.0;
              const double sv = present ? st[pos].variance : 0.0;
              if (!same_bits(sx, dense.x[ui][uk]) || !same_bits(sy, dense.y[ui][uk]) ||
                  sv != prob.variance[ui][uk]) {
                if (mismatches++ == 0) {
                  std::ostringstream os;
                  os.precision(17);
                  os << "after " << l << " rounds, agent " << i << ", cell " << k << ": sparse ("
                     << sx << ", " << sy << ", " << sv << ") dense (" << dense.x[ui][uk] << ", "
                     << dense.y[ui][uk] << ", " << prob.variance[ui][uk] << ")";
                  first = os.str();
                }
              }
              ++compared;
              if (present) ++pos;
            }
          }
          if (l == kRounds) break;
          dense = flockmap::test::dense_round(prob, dense, p, l);
          sparse = flockmap::test::sparse_round(sparse, prob.adjacency, prob.range, p, l);
        }
        INFO("first mismatch: " << first);
        CHECK(mismatches == 0);
        CHECK(presence_errors == 0);
        CHECK(order_errors == 0);
      }
    }
  }
  std::printf(
      "sparse vs dense: %d (agent, cell, round) values compared bit for bit, %d of them absent "
      "because the information had not reached the agent yet\n",
      compared, out_of_reach);
  CHECK(out_of_reach > 0);
}
