#include "flockmap/core/graph.hpp"

#include <algorithm>
#include <numeric>

namespace flockmap::core {

std::vector<int> neighbours_of(int i, const std::vector<Vec2>& positions, double r) {
  std::vector<int> out;
  const double r2 = r * r;
  const Vec2& qi = positions[static_cast<std::size_t>(i)];
  for (int j = 0; j < static_cast<int>(positions.size()); ++j) {
    if (j != i && (positions[static_cast<std::size_t>(j)] - qi).squaredNorm() <= r2) {
      out.push_back(j);
    }
  }
  return out;
}

std::vector<std::vector<int>> neighbour_sets(const std::vector<Vec2>& positions, double r) {
  std::vector<std::vector<int>> out(positions.size());
  for (int i = 0; i < static_cast<int>(positions.size()); ++i) {
    out[static_cast<std::size_t>(i)] = neighbours_of(i, positions, r);
  }
  return out;
}

int connected_components(const std::vector<std::vector<int>>& adjacency) {
  std::vector<int> label(adjacency.size(), -1);
  int components = 0;
  std::vector<int> stack;
  for (std::size_t s = 0; s < adjacency.size(); ++s) {
    if (label[s] >= 0) continue;
    label[s] = components;
    stack.assign(1, static_cast<int>(s));
    while (!stack.empty()) {
      const int v = stack.back();
      stack.pop_back();
      for (int w : adjacency[static_cast<std::size_t>(v)]) {
        if (label[static_cast<std::size_t>(w)] < 0) {
          label[static_cast<std::size_t>(w)] = components;
          stack.push_back(w);
        }
      }
    }
    ++components;
  }
  return components;
}

std::vector<AgentId> select_informed(const std::vector<AgentId>& ids,
                                     const std::vector<Vec2>& positions, const Vec2& target,
                                     int k) {
  std::vector<std::size_t> order(ids.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const double da = (positions[a] - target).squaredNorm();
    const double db = (positions[b] - target).squaredNorm();
    return da != db ? da < db : ids[a] < ids[b];
  });
  std::vector<AgentId> out;
  for (std::size_t i = 0; i < order.size() && static_cast<int>(out.size()) < k; ++i) {
    out.push_back(ids[order[i]]);
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace flockmap::core
