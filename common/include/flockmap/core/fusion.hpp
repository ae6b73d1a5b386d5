#pragma once

#include <string_view>
#include <vector>

#include "flockmap/core/consensus.hpp"
#include "flockmap/core/measurement.hpp"

namespace flockmap::core {

/// Temporal protocol (ALGORITHMS.md section 6).
enum class TemporalMode {
  weighted,  ///< (27)-(29) with the off-by-one fixed
  average,   ///< the paper's "normal average" of the per-step estimates
};

std::string_view to_string(TemporalMode m);
bool parse_temporal_mode(std::string_view s, TemporalMode& out);

/// One agent's fused map over time. A cell never estimated is unknown (estimate NaN,
/// confidence 0), not 0. The confidence is Wbar = sum of W in both modes.
class TemporalFusion {
 public:
  TemporalFusion(int cells, TemporalMode mode);

  /// Folds in the estimates of one step (cells absent from `step` are left as they are).
  /// @pre every cell id in [0, cells), confidence > 0.
  void add(const std::vector<CellEstimate>& step);

  bool known(CellId k) const { return wbar_[static_cast<std::size_t>(k)] > 0.0; }
  double estimate(CellId k) const;
  double confidence(CellId k) const { return wbar_[static_cast<std::size_t>(k)]; }
  int cells() const { return static_cast<int>(wbar_.size()); }
  /// Every known cell, in increasing id.
  std::vector<CellEstimate> known_cells() const;

 private:
  TemporalMode mode_;
  std::vector<double> wbar_;
  std::vector<double> value_;  // weighted: Ebar; average: sum of E
  std::vector<int> count_;     // average only
};

/// Best linear unbiased estimate from every measurement: sum m / V / sum 1 / V per cell.
class CentralizedFusion {
 public:
  explicit CentralizedFusion(int cells);
  void add(const std::vector<Measurement>& measurements);
  bool known(CellId k) const { return info_[static_cast<std::size_t>(k)] > 0.0; }
  /// NaN where no measurement was taken.
  double estimate(CellId k) const;
  int cells() const { return static_cast<int>(info_.size()); }

  /// Its whole state (sum m / V and sum 1 / V per cell), to be kept and restored exactly (a
  /// restarted monitor resumes from it).
  const std::vector<double>& weighted_sums() const { return weighted_sum_; }
  const std::vector<double>& information() const { return info_; }
  /// @pre both of size cells().
  void restore(std::vector<double> weighted_sums, std::vector<double> information);

 private:
  std::vector<double> weighted_sum_;
  std::vector<double> info_;
};

}  // namespace flockmap::core
