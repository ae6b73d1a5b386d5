#include "flockmap/core/grid.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace flockmap::core {

namespace {
int lattice_points(double lo, double hi, double spacing, const char* axis) {
  const double cells = (hi - lo) / spacing;
  const double rounded = std::round(cells);
  if (std::abs(cells - rounded) > 1e-9 * std::max(1.0, rounded)) {
    throw std::invalid_argument(std::string("the ") + axis +
                                " extent is not a whole number of cells of that spacing");
  }
  if (rounded > 1e7) throw std::invalid_argument("the grid is too large");
  return static_cast<int>(rounded) + 1;
}
}  // namespace

Grid::Grid(double x_min, double x_max, double y_min, double y_max, double spacing)
    : x_min_(x_min), y_min_(y_min), spacing_(spacing) {
  if (!std::isfinite(x_min) || !std::isfinite(x_max) || !std::isfinite(y_min) ||
      !std::isfinite(y_max) || !std::isfinite(spacing)) {
    throw std::invalid_argument("grid bounds and spacing must be finite");
  }
  if (!(spacing > 0.0)) throw std::invalid_argument("spacing must be positive");
  if (!(x_max > x_min)) throw std::invalid_argument("x max must exceed x min");
  if (!(y_max > y_min)) throw std::invalid_argument("y max must exceed y min");
  nx_ = lattice_points(x_min, x_max, spacing, "x");
  ny_ = lattice_points(y_min, y_max, spacing, "y");
  if (static_cast<double>(nx_) * ny_ > 2e9) throw std::invalid_argument("the grid is too large");
}

Vec2 Grid::centre(CellId k) const {
  const int ix = k % nx_;
  const int iy = k / nx_;
  return {x_min_ + ix * spacing_, y_min_ + iy * spacing_};
}

void Grid::cells_within(const Vec2& q, double r, std::vector<CellId>& out) const {
  out.clear();
  if (!(r >= 0.0) || !std::isfinite(r) || !q.allFinite()) return;
  // Entirely outside the grid (this also keeps the index arithmetic below within int).
  if (q.x() + r < x_min_ || q.x() - r > x_max() || q.y() + r < y_min_ || q.y() - r > y_max()) {
    return;
  }
  const int iy0 = std::max(0, static_cast<int>(std::ceil((q.y() - r - y_min_) / spacing_)) - 1);
  const int iy1 =
      std::min(ny_ - 1, static_cast<int>(std::floor((q.y() + r - y_min_) / spacing_)) + 1);
  const int ix0 = std::max(0, static_cast<int>(std::ceil((q.x() - r - x_min_) / spacing_)) - 1);
  const int ix1 =
      std::min(nx_ - 1, static_cast<int>(std::floor((q.x() + r - x_min_) / spacing_)) + 1);
  const double r2 = r * r;
  for (int iy = iy0; iy <= iy1; ++iy) {
    const double dy = y_min_ + iy * spacing_ - q.y();
    for (int ix = ix0; ix <= ix1; ++ix) {
      const double dx = x_min_ + ix * spacing_ - q.x();
      if (dx * dx + dy * dy <= r2) out.push_back(iy * nx_ + ix);
    }
  }
}

std::vector<double> Grid::sample(const Field& field) const {
  std::vector<double> v(static_cast<std::size_t>(size()));
  for (CellId k = 0; k < size(); ++k) v[static_cast<std::size_t>(k)] = field.at(centre(k));
  return v;
}

}  // namespace flockmap::core
