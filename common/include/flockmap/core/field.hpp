#pragma once

#include <memory>
#include <string>
#include <vector>

#include "flockmap/core/types.hpp"

namespace flockmap::core {

/// A scalar field F(x, y) over the plane (ALGORITHMS.md section 1).
class Field {
 public:
  virtual ~Field() = default;
  virtual double at(const Vec2& z) const = 0;
};

/// theta * N(z; mean, cov): one term of the paper's mixture (1)-(2).
struct Gaussian {
  double theta = 0.0;
  Vec2 mean = Vec2::Zero();
  Eigen::Matrix2d cov = Eigen::Matrix2d::Identity();
};

/// Mixture of bivariate Gaussians, F(z) = sum_j theta_j phi_j(z).
class GaussianMixtureField final : public Field {
 public:
  /// @pre every covariance is symmetric positive definite (checked: throws std::invalid_argument).
  explicit GaussianMixtureField(std::vector<Gaussian> terms);
  double at(const Vec2& z) const override;
  const std::vector<Gaussian>& terms() const { return terms_; }

 private:
  struct Term {
    double scale;  // theta / sqrt(det(C) (2 pi)^2)
    Vec2 mean;
    Eigen::Matrix2d inv_cov;
  };
  std::vector<Gaussian> terms_;
  std::vector<Term> compiled_;
};

/// The field of the paper's mapping experiment (K = 4, theta = [20, 50, 35, 40]).
std::vector<Gaussian> paper_field_terms();

/// Values given on a regular lattice (for instance read from a CSV file), interpolated
/// bilinearly; outside the lattice the field is undefined and at() throws std::out_of_range.
class LatticeField final : public Field {
 public:
  /// values[iy * nx + ix] is the value at (x0 + ix * dx, y0 + iy * dy).
  /// @pre nx, ny >= 2, dx, dy > 0, values.size() == nx * ny, all values finite.
  LatticeField(double x0, double y0, double dx, double dy, int nx, int ny,
               std::vector<double> values);
  double at(const Vec2& z) const override;

 private:
  double x0_, y0_, dx_, dy_;
  int nx_, ny_;
  std::vector<double> values_;
};

/// Reads a lattice field from CSV with header "x,y,value", one row per lattice point in any
/// order. Throws std::runtime_error naming the file and line on any defect.
std::unique_ptr<LatticeField> read_lattice_field_csv(const std::string& path);

}  // namespace flockmap::core
