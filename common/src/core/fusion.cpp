#include "flockmap/core/fusion.hpp"

#include <cassert>
#include <limits>
#include <utility>

namespace flockmap::core {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}

std::string_view to_string(TemporalMode m) {
  return m == TemporalMode::weighted ? "weighted" : "average";
}

bool parse_temporal_mode(std::string_view s, TemporalMode& out) {
  if (s == "weighted") {
    out = TemporalMode::weighted;
  } else if (s == "average") {
    out = TemporalMode::average;
  } else {
    return false;
  }
  return true;
}

TemporalFusion::TemporalFusion(int cells, TemporalMode mode)
    : mode_(mode),
      wbar_(static_cast<std::size_t>(cells), 0.0),
      value_(static_cast<std::size_t>(cells), 0.0),
      count_(mode == TemporalMode::average ? static_cast<std::size_t>(cells) : 0, 0) {}

void TemporalFusion::add(const std::vector<CellEstimate>& step) {
  for (const auto& e : step) {
    const auto k = static_cast<std::size_t>(e.cell);
    const double previous = wbar_[k];
    const double total = previous + e.confidence;
    if (mode_ == TemporalMode::weighted) {
      // (27)-(29) as intended: Ebar(t) = (Wbar(t-1) Ebar(t-1) + W(t) E(t)) / Wbar(t).
      value_[k] = (previous * value_[k] + e.confidence * e.estimate) / total;
    } else {
      value_[k] += e.estimate;
      ++count_[k];
    }
    wbar_[k] = total;
  }
}

double TemporalFusion::estimate(CellId k) const {
  const auto i = static_cast<std::size_t>(k);
  if (!(wbar_[i] > 0.0)) return kNaN;
  return mode_ == TemporalMode::weighted ? value_[i] : value_[i] / count_[i];
}

std::vector<CellEstimate> TemporalFusion::known_cells() const {
  std::vector<CellEstimate> out;
  for (CellId k = 0; k < cells(); ++k) {
    if (known(k)) out.push_back({k, estimate(k), confidence(k)});
  }
  return out;
}

CentralizedFusion::CentralizedFusion(int cells)
    : weighted_sum_(static_cast<std::size_t>(cells), 0.0),
      info_(static_cast<std::size_t>(cells), 0.0) {}

void CentralizedFusion::add(const std::vector<Measurement>& measurements) {
  for (const auto& m : measurements) {
    const auto k = static_cast<std::size_t>(m.cell);
    weighted_sum_[k] += m.value / m.variance;
    info_[k] += 1.0 / m.variance;
  }
}

void CentralizedFusion::restore(std::vector<double> weighted_sums,
                                std::vector<double> information) {
  assert(weighted_sums.size() == info_.size() && information.size() == info_.size());
  weighted_sum_ = std::move(weighted_sums);
  info_ = std::move(information);
}

double CentralizedFusion::estimate(CellId k) const {
  const auto i = static_cast<std::size_t>(k);
  return info_[i] > 0.0 ? weighted_sum_[i] / info_[i] : kNaN;
}

}  // namespace flockmap::core
