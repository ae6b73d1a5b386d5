// Algorithm 4 with the paper scenario's gains: a flock from random starts settles into an
// alpha-lattice.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "flockmap/core/flocking.hpp"
#include "flockmap/core/graph.hpp"
#include "flockmap/scenario/scenario.hpp"

using namespace flockmap;

TEST_CASE("7 agents from random starts settle into an alpha-lattice", "[flocking]") {
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    scenario::Scenario s = scenario::builtin_paper_scenario();
    scenario::Overrides o;
    o.seed = seed;
    scenario::apply_overrides(s, o);
    const core::FlockingParams& p = s.flocking;
    std::vector<core::Kinematics> k;
    for (const auto& q : s.start_positions()) k.push_back({q, core::Vec2::Zero()});

    // No leader: only the alpha-lattice term (34), 100 s of simulated time.
    std::vector<core::Vec2> q(k.size());
    std::vector<core::Vec2> u(k.size());
    for (int t = 0; t < 5000; ++t) {
      for (std::size_t i = 0; i < k.size(); ++i) q[i] = k[i].q;
      const auto nb = core::neighbour_sets(q, p.r);
      for (std::size_t i = 0; i < k.size(); ++i) {
        std::vector<core::Kinematics> n;
        for (int j : nb[i]) n.push_back(k[static_cast<std::size_t>(j)]);
        u[i] = core::flocking_control(k[i], n, nullptr, nullptr, p);
      }
      for (std::size_t i = 0; i < k.size(); ++i) core::integrate(k[i], u[i], s.dt);
    }

    for (std::size_t i = 0; i < k.size(); ++i) q[i] = k[i].q;
    const auto nb = core::neighbour_sets(q, p.r);
    double nearest = 1e300, lo = 1e300, hi = 0.0;
    for (std::size_t i = 0; i < q.size(); ++i) {
      for (std::size_t j = 0; j < q.size(); ++j) {
        if (j != i) nearest = std::min(nearest, (q[i] - q[j]).norm());
      }
      for (int j : nb[i]) {
        const double dist = (q[i] - q[static_cast<std::size_t>(j)]).norm();
        lo = std::min(lo, dist);
        hi = std::max(hi, dist);
      }
    }
    std::printf(
        "seed %llu: neighbour distances [%.4f, %.4f] (d = %.2f), nearest pair %.4f, "
        "components %d\n",
        static_cast<unsigned long long>(seed), lo, hi, p.d, nearest,
        core::connected_components(nb));
    CHECK(core::connected_components(nb) == 1);
    CHECK(lo >= 0.85 * p.d);
    CHECK(hi <= 1.15 * p.d);
    CHECK(nearest >= 0.5 * p.d);
  }
}
