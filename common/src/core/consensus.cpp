#include "flockmap/core/consensus.hpp"

#include <algorithm>
#include <limits>

namespace flockmap::core {

std::string_view to_string(WeightDesign d) {
  switch (d) {
    case WeightDesign::ratio:
      return "ratio";
    case WeightDesign::wd1:
      return "wd1";
    case WeightDesign::wd2:
      return "wd2";
  }
  return "?";
}

bool parse_weight_design(std::string_view s, WeightDesign& out) {
  if (s == "ratio") {
    out = WeightDesign::ratio;
  } else if (s == "wd1") {
    out = WeightDesign::wd1;
  } else if (s == "wd2") {
    out = WeightDesign::wd2;
  } else {
    return false;
  }
  return true;
}

double wd1_edge_constant(const ConsensusParams& p, double r_i, double r_j, int degree_i,
                         int degree_j) {
  const int d = std::max(degree_i, degree_j);
  return p.f_w1 * (p.c_v / (r_i * r_i) + p.c_v / (r_j * r_j)) / static_cast<double>(d);
}

ConsensusState consensus_init(const std::vector<Measurement>& measurements, double sensing_range,
                              const ConsensusParams& params) {
  ConsensusState s;
  s.reserve(measurements.size());
  const double c2 = wd2_node_constant(params, sensing_range);
  for (const auto& m : measurements) {
    CellState c{m.cell, 0.0, 0.0, m.variance};
    switch (params.design) {
      case WeightDesign::ratio:
        c.x = m.value / m.variance;
        c.y = 1.0 / m.variance;
        break;
      case WeightDesign::wd1:
        c.x = m.value;
        c.y = 0.0;  // w_ii is known after the first exchange
        break;
      case WeightDesign::wd2:
        c.x = m.value;
        c.y = c2 / m.variance;
        break;
    }
    s.push_back(c);
  }
  return s;
}

namespace {

// Per-neighbour constants of one update, in the neighbours' id order.
struct Edge {
  const ConsensusState* state;
  std::size_t pos;         // merge cursor
  double metropolis;       // M_ij
  double wd1_constant;     // c_w1 on the edge
  double wd1_nonobserver;  // V_max of the neighbour
};

constexpr CellId kEnd = std::numeric_limits<CellId>::max();

CellId cursor_cell(const ConsensusState& s, std::size_t pos) {
  return pos < s.size() ? s[pos].cell : kEnd;
}

}  // namespace

ConsensusState consensus_update(const NodeView& self, const std::vector<NodeView>& neighbours,
                                const ConsensusParams& params, int round) {
  // The degree this node announced for the step, not how many neighbours are heard this round:
  // its neighbours weigh their edge with the same number, so the weights stay symmetric.
  const int degree = std::max(self.degree, static_cast<int>(neighbours.size()));
  std::vector<Edge> edges;
  edges.reserve(neighbours.size());
  double metropolis_sum = 0.0;
  for (const auto& n : neighbours) {
    Edge e{n.state, 0, metropolis_weight(degree, n.degree),
           wd1_edge_constant(params, self.sensing_range, n.sensing_range, degree, n.degree),
           wd1_nonobserver_variance(params, n.sensing_range)};
    metropolis_sum += e.metropolis;
    edges.push_back(e);
  }
  const double metropolis_self = 1.0 - metropolis_sum;
  const double self_nonobserver = wd1_nonobserver_variance(params, self.sensing_range);
  const double c2 = wd2_node_constant(params, self.sensing_range);

  const ConsensusState& mine = *self.state;
  std::size_t my_pos = 0;
  ConsensusState out;
  out.reserve(mine.size() + (edges.empty() ? 0 : edges.front().state->size()));

  // Values of the current cell at each neighbour (0 where absent), reused across cells.
  std::vector<const CellState*> at(edges.size());
  std::vector<double> w(edges.size());  // weight design 1 edge weights of the current cell
  while (true) {
    CellId k = cursor_cell(mine, my_pos);
    for (const auto& e : edges) k = std::min(k, cursor_cell(*e.state, e.pos));
    if (k == kEnd) break;

    const CellState* me = cursor_cell(mine, my_pos) == k ? &mine[my_pos++] : nullptr;
    for (std::size_t j = 0; j < edges.size(); ++j) {
      Edge& e = edges[j];
      at[j] = cursor_cell(*e.state, e.pos) == k ? &(*e.state)[e.pos++] : nullptr;
    }
    const double xi = me ? me->x : 0.0;
    const double yi = me ? me->y : 0.0;
    const double vi = me ? me->variance : 0.0;
    CellState next{k, 0.0, 0.0, vi};

    // Filter 2 (Metropolis): the confidence, and both quantities of the ratio consensus.
    auto metropolis = [&](double own, auto value_of) {
      double acc = metropolis_self * own;
      for (std::size_t j = 0; j < edges.size(); ++j) {
        if (at[j]) acc += edges[j].metropolis * value_of(*at[j]);
      }
      return acc;
    };
    const auto y_of = [](const CellState& c) { return c.y; };
    const auto x_of = [](const CellState& c) { return c.x; };

    switch (params.design) {
      case WeightDesign::ratio:
        next.x = metropolis(xi, x_of);
        next.y = metropolis(yi, y_of);
        break;
      case WeightDesign::wd1: {
        const bool observes = vi > 0.0;
        const double v_self = observes ? vi : self_nonobserver;
        double sum = 0.0;
        for (std::size_t j = 0; j < edges.size(); ++j) {
          const double vj = at[j] ? at[j]->variance : 0.0;
          w[j] = (observes || vj > 0.0)
                     ? edges[j].wd1_constant / (v_self + (vj > 0.0 ? vj : edges[j].wd1_nonobserver))
                     : 0.0;
          sum += w[j];
        }
        const double w_self = 1.0 - sum;
        double acc = w_self * xi;
        for (std::size_t j = 0; j < edges.size(); ++j) {
          if (at[j]) acc += w[j] * at[j]->x;
        }
        next.x = acc;
        next.y = round == 0 ? (observes ? w_self : 0.0) : metropolis(yi, y_of);
        break;
      }
      case WeightDesign::wd2: {
        // Row-stochastic over the neighbours heard (design 2 is not symmetric anyway).
        if (edges.empty()) {
          next.x = xi;
        } else {
          const double w_self = vi > 0.0 ? c2 / vi : 0.0;
          const double w_nb = (1.0 - w_self) / static_cast<double>(edges.size());
          double acc = w_self * xi;
          for (std::size_t j = 0; j < edges.size(); ++j) {
            if (at[j]) acc += w_nb * at[j]->x;
          }
          next.x = acc;
        }
        next.y = metropolis(yi, y_of);
        break;
      }
    }
    out.push_back(next);
  }
  return out;
}

std::vector<CellEstimate> consensus_result(const ConsensusState& state, WeightDesign design) {
  std::vector<CellEstimate> out;
  out.reserve(state.size());
  for (const auto& c : state) {
    if (!(c.y > 0.0)) continue;
    out.push_back({c.cell, design == WeightDesign::ratio ? c.x / c.y : c.x, c.y});
  }
  return out;
}

}  // namespace flockmap::core
