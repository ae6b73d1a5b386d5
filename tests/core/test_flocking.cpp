// Flocking building blocks (ALGORITHMS.md section 8, Olfati-Saber 2006): sigma-norm, bump,
// action function, and the alpha-lattice gradient term checked against the finite-difference
// gradient of the collective potential U, whose pair potential psi_alpha is integrated here
// by composite Gauss-Legendre quadrature from an independent phi_alpha.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

#include <catch2/catch.hpp>

#include "flockmap/core/flocking.hpp"
#include "flockmap/core/random.hpp"

namespace {

using flockmap::core::FlockingParams;
using flockmap::core::Kinematics;
using flockmap::core::Rng;
using flockmap::core::Vec2;

constexpr double kPi = 3.14159265358979323846;

/// The parameters of this test: epsilon 0.1, h 0.7, a = b = 5, r 1.2, d 1.0, c1_alpha 1 and
/// c2_alpha 0, so that only the gradient part of (34) acts.
FlockingParams test_params() {
  FlockingParams p;
  p.epsilon = 0.1;
  p.h = 0.7;
  p.phi_a = 5.0;
  p.phi_b = 5.0;
  p.r = 1.2;
  p.d = 1.0;
  p.c1_alpha = 1.0;
  p.c2_alpha = 0.0;
  return p;
}

// An independent phi_alpha, from the formulas of section 8.
struct Reference {
  double eps, h, a, b, r_alpha, d_alpha;

  explicit Reference(const FlockingParams& p)
      : eps(p.epsilon), h(p.h), a(p.phi_a), b(p.phi_b), r_alpha(sigma(p.r)), d_alpha(sigma(p.d)) {}

  double sigma(double dist) const { return (std::sqrt(1.0 + eps * dist * dist) - 1.0) / eps; }
  double rho(double z) const {
    if (z < 0.0) return 0.0;
    if (z < h) return 1.0;
    if (z <= 1.0) return 0.5 * (1.0 + std::cos(kPi * (z - h) / (1.0 - h)));
    return 0.0;
  }
  double phi(double z) const {
    const double c = std::abs(a - b) / std::sqrt(4.0 * a * b);
    const double s = z + c;
    return 0.5 * ((a + b) * s / std::sqrt(1.0 + s * s) + (a - b));
  }
  double phi_alpha(double z) const { return rho(z / r_alpha) * phi(z - d_alpha); }
};

/// Gauss-Legendre nodes and weights on [-1, 1] (Newton on P_n from the Chebyshev guesses).
struct GaussLegendre {
  std::vector<double> x, w;
  explicit GaussLegendre(int n) {
    for (int i = 1; i <= n; ++i) {
      double z = std::cos(kPi * (i - 0.25) / (n + 0.5));
      double dp = 0.0;
      for (int it = 0; it < 100; ++it) {
        double p0 = 1.0, p1 = z;
        for (int k = 2; k <= n; ++k) {
          const double p2 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p0) / k;
          p0 = p1;
          p1 = p2;
        }
        dp = n * (z * p1 - p0) / (z * z - 1.0);
        const double dz = p1 / dp;
        z -= dz;
        if (std::abs(dz) < 1e-16) break;
      }
      x.push_back(z);
      w.push_back(2.0 / ((1.0 - z * z) * dp * dp));
    }
  }
  /// Composite rule on [lo, hi] with `panels` equal panels.
  template <class F>
  double integrate(F f, double lo, double hi, int panels) const {
    double sum = 0.0;
    const double width = (hi - lo) / panels;
    for (int k = 0; k < panels; ++k) {
      const double mid = lo + (k + 0.5) * width;
      double s = 0.0;
      for (std::size_t j = 0; j < x.size(); ++j) s += w[j] * f(mid + 0.5 * width * x[j]);
      sum += 0.5 * width * s;
    }
    return sum;
  }
};

const GaussLegendre& gauss() {
  static const GaussLegendre g(16);
  return g;
}

/// psi_alpha(z) = integral from d_alpha to z of phi_alpha, split at the bump's kinks
/// (h r_alpha and r_alpha), where phi_alpha is only C^1, so each piece is analytic.
double psi_alpha(const Reference& ref, double z) {
  const double lo = std::min(ref.d_alpha, z), hi = std::max(ref.d_alpha, z);
  std::vector<double> cuts{lo};
  for (double k : {ref.h * ref.r_alpha, ref.r_alpha}) {
    if (k > lo && k < hi) cuts.push_back(k);
  }
  cuts.push_back(hi);
  double sum = 0.0;
  for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
    sum += gauss().integrate([&](double s) { return ref.phi_alpha(s); }, cuts[i], cuts[i + 1], 8);
  }
  return z >= ref.d_alpha ? sum : -sum;
}

/// U(q) = 1/2 sum_i sum_{j != i} psi_alpha(||q_j - q_i||_sigma) = sum over pairs i < j.
double potential(const Reference& ref, const std::vector<Vec2>& q) {
  double u = 0.0;
  for (std::size_t i = 0; i < q.size(); ++i) {
    for (std::size_t j = i + 1; j < q.size(); ++j)
      u += psi_alpha(ref, ref.sigma((q[j] - q[i]).norm()));
  }
  return u;
}

/// Checks alpha_term of every agent against -grad U by central differences. Neighbours are
/// the agents within r (an agent beyond r contributes nothing to U's gradient either).
/// Returns the largest discrepancy.
double check_gradient(const std::vector<Vec2>& q, const FlockingParams& p) {
  const Reference ref(p);
  const double step = 1e-5;
  double worst = 0.0;
  for (std::size_t i = 0; i < q.size(); ++i) {
    Kinematics self{q[i], Vec2::Zero()};
    std::vector<Kinematics> nb;
    for (std::size_t j = 0; j < q.size(); ++j) {
      if (j != i && (q[j] - q[i]).norm() <= p.r) nb.push_back({q[j], Vec2::Zero()});
    }
    const Vec2 force = flockmap::core::alpha_term(self, nb, p);
    Vec2 fd;
    for (int c = 0; c < 2; ++c) {
      std::vector<Vec2> plus = q, minus = q;
      plus[i](c) += step;
      minus[i](c) -= step;
      fd(c) = -(potential(ref, plus) - potential(ref, minus)) / (2.0 * step);
    }
    INFO("agent " << i << ": alpha term (" << force.x() << ", " << force.y() << "), -grad U ("
                  << fd.x() << ", " << fd.y() << ")");
    CHECK((force - fd).norm() <= 1e-7 * std::max(1.0, fd.norm()));
    CHECK(force.norm() > 1e-3);  // not a trivially zero force
    worst = std::max(worst, (force - fd).norm());
  }
  return worst;
}

struct PairStats {
  int repulsive = 0, transition = 0, beyond = 0;
};

PairStats pair_stats(const std::vector<Vec2>& q, const Reference& ref, double r) {
  PairStats s;
  for (std::size_t i = 0; i < q.size(); ++i) {
    for (std::size_t j = i + 1; j < q.size(); ++j) {
      const double dist = (q[j] - q[i]).norm();
      const double z = ref.sigma(dist);
      if (dist > r) {
        ++s.beyond;
      } else if (z >= ref.h * ref.r_alpha && z > ref.d_alpha) {
        ++s.transition;  // attractive, inside the bump's fall-off
      } else if (z < ref.d_alpha) {
        ++s.repulsive;
      }
    }
  }
  return s;
}

}  // namespace

TEST_CASE("sigma-norm and its gradient", "[flocking]") {
  // z = (3, 4): ||z||^2 = 25, sqrt(1 + 0.1 * 25) = sqrt(3.5); (sqrt(3.5) - 1) / 0.1
  const Vec2 z(3.0, 4.0);
  const double expected = (std::sqrt(3.5) - 1.0) / 0.1;  // 8.7082869338697069
  CHECK(flockmap::core::sigma_norm(z, 0.1) == Approx(8.7082869338697069).epsilon(1e-15));
  CHECK(flockmap::core::sigma_norm(z, 0.1) == Approx(expected).epsilon(1e-15));
  CHECK(flockmap::core::sigma_norm(5.0, 0.1) == Approx(expected).epsilon(1e-15));
  CHECK(flockmap::core::sigma_norm(Vec2::Zero(), 0.1) == 0.0);
  // n = z / sqrt(3.5), and it is the gradient of the sigma-norm (central differences).
  const Vec2 n = flockmap::core::sigma_gradient(z, 0.1);
  CHECK(n.x() == Approx(3.0 / std::sqrt(3.5)).epsilon(1e-15));
  CHECK(n.y() == Approx(4.0 / std::sqrt(3.5)).epsilon(1e-15));
  const double e = 1e-6;
  for (int c = 0; c < 2; ++c) {
    Vec2 zp = z, zm = z;
    zp(c) += e;
    zm(c) -= e;
    const double fd =
        (flockmap::core::sigma_norm(zp, 0.1) - flockmap::core::sigma_norm(zm, 0.1)) / (2.0 * e);
    CHECK(n(c) == Approx(fd).epsilon(1e-8));
  }
}

TEST_CASE("Bump function rho_h", "[flocking]") {
  const double h = 0.7;
  CHECK(flockmap::core::bump(0.0, h) == 1.0);
  CHECK(flockmap::core::bump(0.35, h) == 1.0);
  CHECK(flockmap::core::bump(h, h) == 1.0);  // (1 + cos 0) / 2
  // z = h + (1 - h) / 3: (1 + cos(pi / 3)) / 2 = 0.75; midpoint: (1 + cos(pi / 2)) / 2 = 0.5
  CHECK(flockmap::core::bump(h + (1.0 - h) / 3.0, h) == Approx(0.75).epsilon(1e-14));
  CHECK(flockmap::core::bump(0.5 * (h + 1.0), h) == Approx(0.5).epsilon(1e-14));
  CHECK(flockmap::core::bump(1.0, h) == Approx(0.0).margin(1e-16));  // (1 + cos pi) / 2
  CHECK(flockmap::core::bump(1.0 + 1e-12, h) == 0.0);
  CHECK(flockmap::core::bump(1.5, h) == 0.0);
  CHECK(flockmap::core::bump(-0.1, h) == 0.0);
}

TEST_CASE("Action function phi", "[flocking]") {
  // a = b = 5: c = 0 and phi(z) = 5 z / sqrt(1 + z^2), odd: phi(0) = 0, sign of z.
  CHECK(flockmap::core::action(0.0, 5.0, 5.0) == 0.0);
  CHECK(flockmap::core::action(1.0, 5.0, 5.0) == Approx(5.0 / std::sqrt(2.0)).epsilon(1e-15));
  CHECK(flockmap::core::action(-1.0, 5.0, 5.0) == Approx(-5.0 / std::sqrt(2.0)).epsilon(1e-15));
  CHECK(flockmap::core::action(0.3, 5.0, 5.0) > 0.0);
  CHECK(flockmap::core::action(-0.3, 5.0, 5.0) < 0.0);
  // a = 1 < b = 3: c = 2 / sqrt(12), sigma1(c) = (b - a) / (a + b) = 1/2, so
  // phi(0) = (4 * 1/2 - 2) / 2 = 0; phi -> a as z -> inf, -> -b as z -> -inf.
  CHECK(flockmap::core::action(0.0, 1.0, 3.0) == Approx(0.0).margin(1e-15));
  CHECK(flockmap::core::action(1e8, 1.0, 3.0) == Approx(1.0).epsilon(1e-12));
  CHECK(flockmap::core::action(-1e8, 1.0, 3.0) == Approx(-3.0).epsilon(1e-12));
  CHECK(flockmap::core::action(0.5, 1.0, 3.0) > 0.0);
  CHECK(flockmap::core::action(-0.5, 1.0, 3.0) < 0.0);
}

TEST_CASE("phi_alpha: zero at d_alpha, repulsive below, attractive above, zero beyond r",
          "[flocking]") {
  const FlockingParams p = test_params();
  const Reference ref(p);
  // r_alpha = (sqrt(1.144) - 1) / 0.1, d_alpha = (sqrt(1.1) - 1) / 0.1
  CHECK(ref.r_alpha == Approx((std::sqrt(1.144) - 1.0) / 0.1).epsilon(1e-15));
  CHECK(flockmap::core::phi_alpha(ref.d_alpha, p) == Approx(0.0).margin(1e-15));
  CHECK(flockmap::core::phi_alpha(0.5 * ref.d_alpha, p) < 0.0);
  CHECK(flockmap::core::phi_alpha(0.5 * (ref.d_alpha + ref.r_alpha), p) > 0.0);
  CHECK(flockmap::core::phi_alpha(ref.r_alpha, p) == Approx(0.0).margin(1e-15));
  for (double f : {1.0 + 1e-9, 1.01, 1.5, 3.0, 100.0}) {
    CHECK(flockmap::core::phi_alpha(f * ref.r_alpha, p) == 0.0);
  }
  // The library's phi_alpha equals the independent one.
  for (int k = 0; k <= 200; ++k) {
    const double z = 1.2 * ref.r_alpha * k / 200.0;
    CHECK(flockmap::core::phi_alpha(z, p) == Approx(ref.phi_alpha(z)).margin(1e-14));
  }
  // An agent beyond r exerts no force.
  const Kinematics self{Vec2(0.0, 0.0), Vec2::Zero()};
  const Vec2 u = flockmap::core::alpha_term(self, {{Vec2(1.3, 0.2), Vec2(1.0, 0.0)}}, p);
  CHECK(u.norm() == 0.0);
}

TEST_CASE("The quadrature of psi is accurate to 1e-12", "[flocking]") {
  // With a = b the action function is 5 s / sqrt(1 + s^2), whose integral from 0 to x is
  // 5 (sqrt(1 + x^2) - 1), an even function: the composite Gauss-Legendre rule over [lo, hi]
  // must give 5 (sqrt(1 + hi^2) - sqrt(1 + lo^2)).
  const GaussLegendre& g = gauss();
  for (double x : {-0.48, -0.2, 0.1, 0.3, 0.7, 2.0}) {
    const double lo = std::min(0.0, x), hi = std::max(0.0, x);
    const double q =
        g.integrate([](double s) { return 5.0 * s / std::sqrt(1.0 + s * s); }, lo, hi, 8);
    CHECK(std::abs(q - 5.0 * (std::sqrt(1.0 + hi * hi) - std::sqrt(1.0 + lo * lo))) < 1e-13);
  }
  // and psi' = phi_alpha (a sanity check on the splitting at the bump's kinks)
  const Reference ref(test_params());
  for (double z : {0.1, 0.45, 0.52, 0.6, 0.69}) {
    const double e = 1e-5;
    const double d = (psi_alpha(ref, z + e) - psi_alpha(ref, z - e)) / (2.0 * e);
    CHECK(d == Approx(ref.phi_alpha(z)).margin(1e-8));
  }
  CHECK(psi_alpha(ref, ref.d_alpha) == 0.0);
}

TEST_CASE("The alpha term's gradient part is -grad U", "[flocking]") {
  const FlockingParams p = test_params();
  const Reference ref(p);

  SECTION("5 agents all within range of each other") {
    // Uniform in a disc of radius r / 2 (so every pair is within r); the first seed with
    // repulsive pairs and attractive pairs in the bump's fall-off.
    std::vector<Vec2> q;
    std::uint64_t seed = 1;
    for (;; ++seed) {
      REQUIRE(seed < 10000);
      Rng rng(seed);
      q.clear();
      while (q.size() < 5) {
        const Vec2 c(rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6));
        if (c.norm() <= 0.6) q.push_back(c);
      }
      const PairStats s = pair_stats(q, ref, p.r);
      if (s.beyond == 0 && s.repulsive > 0 && s.transition > 0) break;
    }
    const PairStats s = pair_stats(q, ref, p.r);
    const double worst = check_gradient(q, p);
    std::printf(
        "flocking gradient, 5 agents within range: seed %llu, %d repulsive pairs, %d in "
        "the fall-off, largest |alpha term + grad U| %.3g\n",
        static_cast<unsigned long long>(seed), s.repulsive, s.transition, worst);
  }

  SECTION("6 agents, some pairs beyond r") {
    std::vector<Vec2> q;
    std::uint64_t seed = 1;
    for (;; ++seed) {
      REQUIRE(seed < 10000);
      Rng rng(seed);
      q.clear();
      for (int i = 0; i < 6; ++i) q.emplace_back(rng.uniform(0.0, 1.6), rng.uniform(0.0, 1.6));
      const PairStats s = pair_stats(q, ref, p.r);
      if (s.beyond > 0 && s.repulsive > 0 && s.transition > 0) break;
    }
    const PairStats s = pair_stats(q, ref, p.r);
    const double worst = check_gradient(q, p);
    std::printf(
        "flocking gradient, 6 agents: seed %llu, %d repulsive pairs, %d in the fall-off, "
        "%d beyond r, largest |alpha term + grad U| %.3g\n",
        static_cast<unsigned long long>(seed), s.repulsive, s.transition, s.beyond, worst);
  }
}

TEST_CASE("The alpha term's velocity part by hand", "[flocking]") {
  FlockingParams p = test_params();
  p.c1_alpha = 0.0;
  p.c2_alpha = 2.0;
  // Distance 0.5: ||.||_sigma / r_alpha < h, so a_ij = 1 and u = 2 * (p_j - p_i).
  const Kinematics self{Vec2(0.0, 0.0), Vec2(0.5, 0.0)};
  const Vec2 u = flockmap::core::alpha_term(self, {{Vec2(0.3, 0.4), Vec2(1.0, -1.0)}}, p);
  CHECK(u.x() == Approx(1.0).epsilon(1e-15));
  CHECK(u.y() == Approx(-2.0).epsilon(1e-15));
}
