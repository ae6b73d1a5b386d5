#pragma once

#include <vector>

#include "flockmap/core/field.hpp"
#include "flockmap/core/types.hpp"

namespace flockmap::core {

/// Rectangular lattice of cell centres: x = x_min + ix * spacing, ix = 0 .. nx-1 (x_max
/// included), likewise for y. Cells are numbered row-major, k = iy * nx + ix.
class Grid {
 public:
  /// @pre x_max > x_min, y_max > y_min, spacing > 0, and both extents whole multiples of
  /// spacing (within 1e-9 of a cell); throws std::invalid_argument otherwise.
  Grid(double x_min, double x_max, double y_min, double y_max, double spacing);

  int nx() const { return nx_; }
  int ny() const { return ny_; }
  int size() const { return nx_ * ny_; }
  double spacing() const { return spacing_; }
  double x_min() const { return x_min_; }
  double x_max() const { return x_min_ + (nx_ - 1) * spacing_; }
  double y_min() const { return y_min_; }
  double y_max() const { return y_min_ + (ny_ - 1) * spacing_; }
  bool contains(CellId k) const { return k >= 0 && k < size(); }

  Vec2 centre(CellId k) const;

  /// Cells whose centre lies within distance r of q (||q - c|| <= r), in increasing id.
  void cells_within(const Vec2& q, double r, std::vector<CellId>& out) const;

  /// F at every cell centre, indexed by cell id.
  std::vector<double> sample(const Field& field) const;

 private:
  double x_min_, y_min_, spacing_;
  int nx_, ny_;
};

}  // namespace flockmap::core
