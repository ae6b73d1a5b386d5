#pragma once

#include <limits>
#include <vector>

#include "flockmap/core/types.hpp"

namespace flockmap::core {

/// Gains and constants of Algorithm 4 (ALGORITHMS.md section 8).
struct FlockingParams {
  double epsilon = 0.1;  ///< sigma-norm parameter, in (0, 1)
  double h = 0.2;        ///< bump parameter, in (0, 1)
  double phi_a = 5.0;    ///< action function a (0 < a <= b); not the ratio-consensus a
  double phi_b = 5.0;    ///< action function b
  double r = 1.2;        ///< interaction (communication) range
  double d = 1.0;        ///< lattice spacing, r / k_c
  double c1_alpha = 1.0;
  double c2_alpha = 2.0;
  double c1_t = 1.0;   ///< navigation position gain (35)
  double c2_t = 2.0;   ///< navigation velocity gain (35)
  double k1 = 0.95;    ///< far-field switch, in (0.9, 1)
  double k2 = 1.0;     ///< far-field position gain
  double k3 = 0.5;     ///< far-field velocity gain
  double k4 = 0.5;     ///< damping radius as a fraction of r, in (0, 1)
  double k_dam = 0.5;  ///< damping gain
};

struct Kinematics {
  Vec2 q = Vec2::Zero();  ///< position
  Vec2 p = Vec2::Zero();  ///< velocity
};

/// ||z||_sigma = (sqrt(1 + eps ||z||^2) - 1) / eps.
double sigma_norm(const Vec2& z, double eps);
/// sigma-norm of a scalar distance.
double sigma_norm(double dist, double eps);
/// n_ij = z / sqrt(1 + eps ||z||^2), the gradient of ||z||_sigma.
Vec2 sigma_gradient(const Vec2& z, double eps);
/// rho_h(z).
double bump(double z, double h);
/// phi(z) = ((a + b) sigma1(z + c) + (a - b)) / 2.
double action(double z, double a, double b);
/// phi_alpha(z) = rho_h(z / r_alpha) phi(z - d_alpha), z a sigma-norm.
double phi_alpha(double z, const FlockingParams& p);

/// Formation term (34) for agent `self` and its neighbours (within r).
Vec2 alpha_term(const Kinematics& self, const std::vector<Kinematics>& neighbours,
                const FlockingParams& p);

/// The target the leader gives an informed agent.
struct Target {
  Vec2 q = Vec2::Zero();
  Vec2 p = Vec2::Zero();
};

/// q_j(0) and q_t(0) of Algorithm 2: agent and target positions when the agent became informed.
struct NavigationMemory {
  Vec2 agent0 = Vec2::Zero();
  Vec2 target0 = Vec2::Zero();
};

/// Navigation term of Algorithm 2 for an informed agent.
Vec2 navigation_term(const Kinematics& self, const Target& target, const NavigationMemory& mem,
                     const FlockingParams& p);
/// Damping term of Algorithm 3 for an informed agent.
Vec2 damping_term(const Kinematics& self, const Target& target, const FlockingParams& p);

/// u_i of (33)/(42): the alpha term, plus navigation and damping when a target is given.
Vec2 flocking_control(const Kinematics& self, const std::vector<Kinematics>& neighbours,
                      const Target* target, const NavigationMemory* mem, const FlockingParams& p);

/// Semi-implicit (symplectic) Euler step of the double integrator (30):
/// p <- p + u dt, then q <- q + p dt; with a speed bound, p is scaled down to max_speed if it
/// is faster. Returns whether it was.
bool integrate(Kinematics& k, const Vec2& u, double dt,
               double max_speed = std::numeric_limits<double>::infinity());

}  // namespace flockmap::core
