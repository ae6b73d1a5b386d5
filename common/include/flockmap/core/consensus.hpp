#pragma once

#include <string_view>
#include <vector>

#include "flockmap/core/measurement.hpp"
#include "flockmap/core/types.hpp"

namespace flockmap::core {

/// How consensus filter 1 weighs neighbours (ALGORITHMS.md sections 4, 5 and 7).
enum class WeightDesign {
  ratio,  ///< exact weighted average: Metropolis on a = m / V and b = 1 / V, E = a / b
  wd1,    ///< the paper's weight design 1 (16)-(19), confidence by Metropolis filter 2
  wd2,    ///< the paper's weight design 2 (20)-(24), confidence by Metropolis filter 2
};

std::string_view to_string(WeightDesign d);
/// Parses "ratio", "wd1" or "wd2"; returns false for anything else.
bool parse_weight_design(std::string_view s, WeightDesign& out);

struct ConsensusParams {
  WeightDesign design = WeightDesign::ratio;
  double c_v = 0.01;  ///< noise constant of (5)
  double f_w1 = 0.9;  ///< c_w1 as a fraction of its bound (19), in (0, 1)
  double f_w2 = 0.9;  ///< c_w2 as a fraction of its bound (24), in (0, 1)
};

/// One cell of one agent's consensus state at one iteration.
struct CellState {
  CellId cell = 0;
  double x = 0.0;         ///< filter 1 iterate (ratio consensus: a)
  double y = 0.0;         ///< filter 2 iterate, the confidence (ratio consensus: b)
  double variance = 0.0;  ///< this agent's own variance V_i^k at this step; 0: not observed
};

/// Sparse consensus state: the cells that carry information, sorted by cell id, unique.
/// A cell is present from the iteration at which information reaches it (it is within that
/// many hops of an observer) even if its value happens to be 0; an absent cell is exactly
/// what the dense iteration holds there: x = y = 0, not observed.
using ConsensusState = std::vector<CellState>;

/// What an agent knows of itself or of a neighbour when it updates.
struct NodeView {
  AgentId id = 0;
  int degree = 0;                         ///< |N(t)|
  double sensing_range = 1.0;             ///< r_s
  const ConsensusState* state = nullptr;  ///< @pre non-null, valid during the call
};

/// x(0) and y(0) of an agent for its measurements (sorted by cell, as measure() gives them).
/// Weight design 1 needs the neighbours' variances for w_ii, so its y(0) is set by the first
/// update (see consensus_update); here it is 0.
ConsensusState consensus_init(const std::vector<Measurement>& measurements, double sensing_range,
                              const ConsensusParams& params);

/// One iteration of (7) and (25) at agent `self`, given the neighbours' iterates of the same
/// round, sorted by id (the summation order). `round` is the iteration index l (0-based).
/// With no neighbours the values are kept (except that weight design 1 still sets its
/// y(0) := w_ii = 1 at round 0). Equal, cell for cell, to the dense iteration over all cells
/// (up to the sign of zero).
///
/// Weight design 1: at round 0 w_ii is first known, so y(0) := w_ii there and the confidence
/// filter runs from round 1 on (L - 1 iterations in L rounds).
ConsensusState consensus_update(const NodeView& self, const std::vector<NodeView>& neighbours,
                                const ConsensusParams& params, int round);

/// The estimate E and confidence W of one cell at the end of the consensus (x(L), y(L)).
struct CellEstimate {
  CellId cell = 0;
  double estimate = 0.0;
  double confidence = 0.0;
};

/// Cells with positive confidence, with E = a / b (ratio) or E = x (wd1, wd2) and W = y.
std::vector<CellEstimate> consensus_result(const ConsensusState& state, WeightDesign design);

/// Metropolis weight (26) between two neighbours.
inline double metropolis_weight(int degree_i, int degree_j) {
  return 1.0 / (1.0 + static_cast<double>(degree_i > degree_j ? degree_i : degree_j));
}

/// c_w1 on edge (i, j): f_w1 (c_v / r_i^2 + c_v / r_j^2) / max(|N_i|, |N_j|) (section 4).
double wd1_edge_constant(const ConsensusParams& p, double r_i, double r_j, int degree_i,
                         int degree_j);

/// c_w2 of node i: f_w2 c_v / r_i^2.
inline double wd2_node_constant(const ConsensusParams& p, double r_i) {
  return p.f_w2 * p.c_v / (r_i * r_i);
}

/// The least confident reading a sensor of range r can have, V_max = 1 + c_v / r^2, which
/// weight design 1 gives a non-observer (section 4).
inline double wd1_nonobserver_variance(const ConsensusParams& p, double r) {
  return 1.0 + p.c_v / (r * r);
}

}  // namespace flockmap::core
