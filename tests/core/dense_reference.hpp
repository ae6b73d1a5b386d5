#pragma once

// An independent dense implementation of the consensus filters of ALGORITHMS.md sections 4, 5
// and 7 (every agent holds every cell), written from the formulas and not from
// common/src/core/consensus.cpp, plus small graph helpers and a driver that runs the library's
// sparse consensus_update over a whole swarm. Tests compare the two.

#include <algorithm>
#include <cstddef>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "flockmap/core/consensus.hpp"
#include "flockmap/core/types.hpp"

namespace flockmap::test {

using Adjacency = std::vector<std::vector<int>>;

/// Neighbour sets (6): j != i with ||q_j - q_i|| <= r, each list in increasing id.
inline Adjacency neighbour_lists(const std::vector<core::Vec2>& q, double r) {
  Adjacency adj(q.size());
  for (std::size_t i = 0; i < q.size(); ++i) {
    for (std::size_t j = 0; j < q.size(); ++j) {
      if (j != i && (q[j] - q[i]).norm() <= r) adj[i].push_back(static_cast<int>(j));
    }
  }
  return adj;
}

/// Hop distances from `source` (-1: unreachable), by breadth-first search.
inline std::vector<int> hop_distances(const Adjacency& adj, int source) {
  std::vector<int> dist(adj.size(), -1);
  std::vector<int> frontier{source};
  dist[static_cast<std::size_t>(source)] = 0;
  for (int level = 1; !frontier.empty(); ++level) {
    std::vector<int> next;
    for (int v : frontier) {
      for (int w : adj[static_cast<std::size_t>(v)]) {
        if (dist[static_cast<std::size_t>(w)] < 0) {
          dist[static_cast<std::size_t>(w)] = level;
          next.push_back(w);
        }
      }
    }
    frontier = std::move(next);
  }
  return dist;
}

inline bool is_connected(const Adjacency& adj) {
  const std::vector<int> d = hop_distances(adj, 0);
  return std::none_of(d.begin(), d.end(), [](int v) { return v < 0; });
}

inline int degree(const Adjacency& adj, int i) {
  return static_cast<int>(adj[static_cast<std::size_t>(i)].size());
}

// ---------------------------------------------------------------------------------------------
// Weight matrices of one cell, built straight from the formulas. Row i holds agent i's weights;
// the diagonal is 1 minus the off-diagonal weights summed in neighbour id order.

/// Metropolis (26): M_ij = 1 / (1 + max(|N_i|, |N_j|)), M_ii = 1 - sum_j M_ij.
inline Eigen::MatrixXd metropolis_matrix(const Adjacency& adj) {
  const int n = static_cast<int>(adj.size());
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    double sum = 0.0;
    for (int j : adj[static_cast<std::size_t>(i)]) {
      m(i, j) = 1.0 / (1.0 + static_cast<double>(std::max(degree(adj, i), degree(adj, j))));
      sum += m(i, j);
    }
    m(i, i) = 1.0 - sum;
  }
  return m;
}

/// Weight design 1 (16)-(19) for one cell. variance[i] = V_i (0: i does not observe; then
/// V_max = 1 + c_v / r_i^2). c_w1 on edge (i, j) = f_w1 (c_v/r_i^2 + c_v/r_j^2) / max degree.
inline Eigen::MatrixXd wd1_matrix(const Adjacency& adj, const std::vector<double>& range,
                                  const std::vector<double>& variance,
                                  const core::ConsensusParams& p) {
  const int n = static_cast<int>(adj.size());
  const auto v_eff = [&](int i) {
    const auto u = static_cast<std::size_t>(i);
    return variance[u] > 0.0 ? variance[u] : 1.0 + p.c_v / (range[u] * range[u]);
  };
  Eigen::MatrixXd w = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    double sum = 0.0;
    for (int j : adj[ui]) {
      const auto uj = static_cast<std::size_t>(j);
      if (variance[ui] > 0.0 || variance[uj] > 0.0) {
        const double c_w1 = p.f_w1 *
                            (p.c_v / (range[ui] * range[ui]) + p.c_v / (range[uj] * range[uj])) /
                            static_cast<double>(std::max(degree(adj, i), degree(adj, j)));
        w(i, j) = c_w1 / (v_eff(i) + v_eff(j));
      }
      sum += w(i, j);
    }
    w(i, i) = 1.0 - sum;
  }
  return w;
}

/// Weight design 2 (20)-(24) for one cell: w_ii = c_w2 / V_i with c_w2 = f_w2 c_v / r_i^2
/// (0 for a non-observer), w_ij = (1 - w_ii) / |N_i|. An isolated node keeps its value.
inline Eigen::MatrixXd wd2_matrix(const Adjacency& adj, const std::vector<double>& range,
                                  const std::vector<double>& variance,
                                  const core::ConsensusParams& p) {
  const int n = static_cast<int>(adj.size());
  Eigen::MatrixXd w = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    if (adj[ui].empty()) {
      w(i, i) = 1.0;
      continue;
    }
    const double c_w2 = p.f_w2 * p.c_v / (range[ui] * range[ui]);
    w(i, i) = variance[ui] > 0.0 ? c_w2 / variance[ui] : 0.0;
    for (int j : adj[ui]) w(i, j) = (1.0 - w(i, i)) / static_cast<double>(degree(adj, i));
  }
  return w;
}

/// x_i' = W_ii x_i + sum_{j in N_i, increasing id} W_ij x_j: self first, then neighbours.
inline double apply_row(const Eigen::MatrixXd& w, const Adjacency& adj, int i,
                        const std::vector<double>& x) {
  double acc = w(i, i) * x[static_cast<std::size_t>(i)];
  for (int j : adj[static_cast<std::size_t>(i)]) acc += w(i, j) * x[static_cast<std::size_t>(j)];
  return acc;
}

// ---------------------------------------------------------------------------------------------
// The dense iteration.

/// Every agent's measurements of every cell of a small grid.
struct DenseProblem {
  Adjacency adjacency;                        ///< neighbour lists, increasing id
  std::vector<double> range;                  ///< r_s of each agent
  std::vector<std::vector<double>> value;     ///< [agent][cell] m_i^k (unused where V = 0)
  std::vector<std::vector<double>> variance;  ///< [agent][cell] V_i^k, 0: not observed

  int agents() const { return static_cast<int>(range.size()); }
  int cells() const { return value.empty() ? 0 : static_cast<int>(value.front().size()); }
  std::vector<double> cell_variances(int k) const {
    std::vector<double> v;
    for (const auto& row : variance) v.push_back(row[static_cast<std::size_t>(k)]);
    return v;
  }
  /// The measurements of agent i, in increasing cell id (the input of consensus_init).
  std::vector<core::Measurement> measurements(int i) const {
    std::vector<core::Measurement> out;
    const auto u = static_cast<std::size_t>(i);
    for (int k = 0; k < cells(); ++k) {
      const auto uk = static_cast<std::size_t>(k);
      if (variance[u][uk] > 0.0) out.push_back({k, value[u][uk], variance[u][uk]});
    }
    return out;
  }
};

/// x[agent][cell], y[agent][cell].
struct DenseState {
  std::vector<std::vector<double>> x, y;
};

/// x(0), y(0): ratio a = m / V, b = 1 / V; wd1 x = m, y = 0 (y(0) = w_ii is set in round 0);
/// wd2 x = m, y = c_w2 / V. Zero wherever the agent does not observe the cell.
inline DenseState dense_init(const DenseProblem& prob, const core::ConsensusParams& p) {
  const auto n = static_cast<std::size_t>(prob.agents());
  const auto c = static_cast<std::size_t>(prob.cells());
  DenseState s{std::vector<std::vector<double>>(n, std::vector<double>(c, 0.0)),
               std::vector<std::vector<double>>(n, std::vector<double>(c, 0.0))};
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t k = 0; k < c; ++k) {
      const double v = prob.variance[i][k];
      if (!(v > 0.0)) continue;
      const double m = prob.value[i][k];
      switch (p.design) {
        case core::WeightDesign::ratio:
          s.x[i][k] = m / v;
          s.y[i][k] = 1.0 / v;
          break;
        case core::WeightDesign::wd1:
          s.x[i][k] = m;
          break;
        case core::WeightDesign::wd2:
          s.x[i][k] = m;
          s.y[i][k] = p.f_w2 * p.c_v / (prob.range[i] * prob.range[i]) / v;
          break;
      }
    }
  }
  return s;
}

/// One synchronous round l of (7) and (25) at every agent and every cell.
inline DenseState dense_round(const DenseProblem& prob, const DenseState& s,
                              const core::ConsensusParams& p, int round) {
  const int n = prob.agents();
  DenseState out = s;
  const Eigen::MatrixXd metropolis = metropolis_matrix(prob.adjacency);
  for (int k = 0; k < prob.cells(); ++k) {
    const auto uk = static_cast<std::size_t>(k);
    const std::vector<double> v = prob.cell_variances(k);
    std::vector<double> xk, yk;
    for (int i = 0; i < n; ++i) {
      xk.push_back(s.x[static_cast<std::size_t>(i)][uk]);
      yk.push_back(s.y[static_cast<std::size_t>(i)][uk]);
    }
    Eigen::MatrixXd w;
    switch (p.design) {
      case core::WeightDesign::ratio:
        w = metropolis;
        break;
      case core::WeightDesign::wd1:
        w = wd1_matrix(prob.adjacency, prob.range, v, p);
        break;
      case core::WeightDesign::wd2:
        w = wd2_matrix(prob.adjacency, prob.range, v, p);
        break;
    }
    for (int i = 0; i < n; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      out.x[ui][uk] = apply_row(w, prob.adjacency, i, xk);
      if (p.design == core::WeightDesign::wd1 && round == 0) {
        out.y[ui][uk] = v[ui] > 0.0 ? w(i, i) : 0.0;  // y(0) = w_ii, known after one exchange
      } else {
        out.y[ui][uk] = apply_row(metropolis, prob.adjacency, i, yk);
      }
    }
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// The library's sparse consensus, run synchronously over a swarm.

/// One round of core::consensus_update at every agent, all reading the round-l states.
inline std::vector<core::ConsensusState> sparse_round(
    const std::vector<core::ConsensusState>& states, const Adjacency& adj,
    const std::vector<double>& range, const core::ConsensusParams& p, int round) {
  std::vector<core::ConsensusState> out(states.size());
  for (std::size_t i = 0; i < states.size(); ++i) {
    const core::NodeView self{static_cast<core::AgentId>(i), static_cast<int>(adj[i].size()),
                              range[i], &states[i]};
    std::vector<core::NodeView> neighbours;
    for (int j : adj[i]) {
      const auto uj = static_cast<std::size_t>(j);
      neighbours.push_back({j, static_cast<int>(adj[uj].size()), range[uj], &states[uj]});
    }
    out[i] = core::consensus_update(self, neighbours, p, round);
  }
  return out;
}

}  // namespace flockmap::test
