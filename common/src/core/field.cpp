#include "flockmap/core/field.hpp"

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include <Eigen/LU>

namespace flockmap::core {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

GaussianMixtureField::GaussianMixtureField(std::vector<Gaussian> terms) : terms_(std::move(terms)) {
  compiled_.reserve(terms_.size());
  for (const auto& g : terms_) {
    const double det = g.cov.determinant();
    if (!(g.cov(0, 0) > 0.0) || !(det > 0.0) || g.cov(0, 1) != g.cov(1, 0)) {
      throw std::invalid_argument("covariance must be symmetric positive definite");
    }
    compiled_.push_back(
        {g.theta / std::sqrt(det * (2.0 * kPi) * (2.0 * kPi)), g.mean, g.cov.inverse()});
  }
}

double GaussianMixtureField::at(const Vec2& z) const {
  double f = 0.0;
  for (const auto& t : compiled_) {
    const Vec2 e = z - t.mean;
    f += t.scale * std::exp(-0.5 * e.dot(t.inv_cov * e));
  }
  return f;
}

std::vector<Gaussian> paper_field_terms() {
  Eigen::Matrix2d c1, c2;
  c1 << 2.25, 0.2999, 0.2999, 2.25;
  c2 << 1.25, 0.1666, 0.1666, 1.25;
  return {{20.0, Vec2(2.0, 2.0), c1},
          {50.0, Vec2(1.0, 0.5), c2},
          {35.0, Vec2(4.3, 3.5), c2},
          {40.0, Vec2(3.0, -3.0), c2}};
}

LatticeField::LatticeField(double x0, double y0, double dx, double dy, int nx, int ny,
                           std::vector<double> values)
    : x0_(x0), y0_(y0), dx_(dx), dy_(dy), nx_(nx), ny_(ny), values_(std::move(values)) {
  if (nx < 2 || ny < 2 || !(dx > 0.0) || !(dy > 0.0) ||
      values_.size() != static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny)) {
    throw std::invalid_argument("lattice needs at least 2 x 2 points and positive spacing");
  }
  for (double v : values_) {
    if (!std::isfinite(v)) throw std::invalid_argument("lattice values must be finite");
  }
}

double LatticeField::at(const Vec2& z) const {
  const double fx = (z.x() - x0_) / dx_;
  const double fy = (z.y() - y0_) / dy_;
  constexpr double kSlack = 1e-9;
  if (!std::isfinite(fx) || !std::isfinite(fy) || fx < -kSlack || fy < -kSlack ||
      fx > nx_ - 1 + kSlack || fy > ny_ - 1 + kSlack) {
    throw std::out_of_range("point outside the field's lattice");
  }
  const int ix = std::min(std::max(static_cast<int>(std::floor(fx)), 0), nx_ - 2);
  const int iy = std::min(std::max(static_cast<int>(std::floor(fy)), 0), ny_ - 2);
  const double tx = std::min(std::max(fx - ix, 0.0), 1.0);
  const double ty = std::min(std::max(fy - iy, 0.0), 1.0);
  auto v = [this](int i, int j) { return values_[static_cast<std::size_t>(j * nx_ + i)]; };
  return (1 - ty) * ((1 - tx) * v(ix, iy) + tx * v(ix + 1, iy)) +
         ty * ((1 - tx) * v(ix, iy + 1) + tx * v(ix + 1, iy + 1));
}

std::unique_ptr<LatticeField> read_lattice_field_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open the field file");
  std::string line;
  int line_no = 0;
  auto fail = [&](const std::string& why) {
    throw std::runtime_error(path + ":" + std::to_string(line_no) + ": " + why);
  };
  if (!std::getline(in, line)) fail("empty file, expected the header x,y,value");
  ++line_no;
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line != "x,y,value") fail("expected the header x,y,value, got '" + line + "'");
  std::map<std::pair<double, double>, double> points;  // (y, x) -> value, sorted row-major
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    std::istringstream row(line);
    std::string cell[3];
    double v[3];
    for (int c = 0; c < 3; ++c) {
      if (!std::getline(row, cell[c], ',')) fail("expected 3 columns");
      std::size_t used = 0;
      try {
        v[c] = std::stod(cell[c], &used);
      } catch (const std::exception&) {
        fail("'" + cell[c] + "' is not a number");
      }
      if (used != cell[c].size() || !std::isfinite(v[c])) {
        fail("'" + cell[c] + "' is not a finite number");
      }
    }
    std::string extra;
    if (std::getline(row, extra)) fail("expected 3 columns");
    if (!points.emplace(std::make_pair(v[1], v[0]), v[2]).second) fail("duplicate point");
  }
  std::map<double, int> xs, ys;
  for (const auto& [yx, value] : points) {
    ys.emplace(yx.first, 0);
    xs.emplace(yx.second, 0);
  }
  const int nx = static_cast<int>(xs.size());
  const int ny = static_cast<int>(ys.size());
  if (nx < 2 || ny < 2) fail("the lattice needs at least 2 distinct x and 2 distinct y");
  if (points.size() != static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny)) {
    fail("the points do not form a complete lattice (" + std::to_string(points.size()) +
         " points for " + std::to_string(nx) + " x " + std::to_string(ny) + ")");
  }
  const double x0 = xs.begin()->first, y0 = ys.begin()->first;
  const double dx = (xs.rbegin()->first - x0) / (nx - 1);
  const double dy = (ys.rbegin()->first - y0) / (ny - 1);
  int i = 0;
  for (auto& [x, idx] : xs) {
    if (std::abs(x - (x0 + i * dx)) > 1e-9 * std::max(1.0, std::abs(dx))) {
      fail("x values are not evenly spaced");
    }
    idx = i++;
  }
  i = 0;
  for (auto& [y, idx] : ys) {
    if (std::abs(y - (y0 + i * dy)) > 1e-9 * std::max(1.0, std::abs(dy))) {
      fail("y values are not evenly spaced");
    }
    idx = i++;
  }
  std::vector<double> values;
  values.reserve(points.size());
  for (const auto& [yx, value] : points) values.push_back(value);  // row-major: y, then x
  return std::make_unique<LatticeField>(x0, y0, dx, dy, nx, ny, std::move(values));
}

}  // namespace flockmap::core
