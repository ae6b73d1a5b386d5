#include "flockmap/core/flocking.hpp"

#include <cmath>

namespace flockmap::core {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

double sigma_norm(const Vec2& z, double eps) {
  return (std::sqrt(1.0 + eps * z.squaredNorm()) - 1.0) / eps;
}

double sigma_norm(double dist, double eps) {
  return (std::sqrt(1.0 + eps * dist * dist) - 1.0) / eps;
}

Vec2 sigma_gradient(const Vec2& z, double eps) {
  return z / std::sqrt(1.0 + eps * z.squaredNorm());
}

double bump(double z, double h) {
  if (z >= 0.0 && z < h) return 1.0;
  if (z >= h && z <= 1.0) return 0.5 * (1.0 + std::cos(kPi * (z - h) / (1.0 - h)));
  return 0.0;
}

double action(double z, double a, double b) {
  const double c = std::abs(a - b) / std::sqrt(4.0 * a * b);
  const double s = z + c;
  return 0.5 * ((a + b) * s / std::sqrt(1.0 + s * s) + (a - b));
}

double phi_alpha(double z, const FlockingParams& p) {
  const double r_alpha = sigma_norm(p.r, p.epsilon);
  const double d_alpha = sigma_norm(p.d, p.epsilon);
  return bump(z / r_alpha, p.h) * action(z - d_alpha, p.phi_a, p.phi_b);
}

Vec2 alpha_term(const Kinematics& self, const std::vector<Kinematics>& neighbours,
                const FlockingParams& p) {
  const double r_alpha = sigma_norm(p.r, p.epsilon);
  Vec2 gradient = Vec2::Zero();
  Vec2 consensus = Vec2::Zero();
  for (const auto& n : neighbours) {
    const Vec2 z = n.q - self.q;
    const double s = sigma_norm(z, p.epsilon);
    gradient += phi_alpha(s, p) * sigma_gradient(z, p.epsilon);
    consensus += bump(s / r_alpha, p.h) * (n.p - self.p);
  }
  return p.c1_alpha * gradient + p.c2_alpha * consensus;
}

Vec2 navigation_term(const Kinematics& self, const Target& target, const NavigationMemory& mem,
                     const FlockingParams& p) {
  const Vec2 e = self.q - target.q;
  const Vec2 ep = self.p - target.p;
  const double dist = e.norm();
  const double dist0 = (mem.agent0 - mem.target0).norm();
  if (dist0 > 0.0 && dist > p.k1 * dist0) {
    return -(p.k2 * e + p.k3 * ep) / dist;
  }
  return -p.c1_t * e - p.c2_t * ep;
}

Vec2 damping_term(const Kinematics& self, const Target& target, const FlockingParams& p) {
  if ((self.q - target.q).norm() < p.k4 * p.r) return -p.k_dam * self.p;
  return Vec2::Zero();
}

Vec2 flocking_control(const Kinematics& self, const std::vector<Kinematics>& neighbours,
                      const Target* target, const NavigationMemory* mem, const FlockingParams& p) {
  Vec2 u = alpha_term(self, neighbours, p);
  if (target != nullptr && mem != nullptr) {
    u += navigation_term(self, *target, *mem, p) + damping_term(self, *target, p);
  }
  return u;
}

bool integrate(Kinematics& k, const Vec2& u, double dt, double max_speed) {
  k.p += u * dt;
  const double speed2 = k.p.squaredNorm();
  const bool clamped = speed2 > max_speed * max_speed;
  if (clamped) k.p *= max_speed / std::sqrt(speed2);
  k.q += k.p * dt;
  return clamped;
}

}  // namespace flockmap::core
