// Neighbour-only poses (protocol/locality.hpp, docs/LOCALITY.md): an agent receives the poses
// of the agents in the tiles around it, everyone's beacons, and every pose that carries a
// membership change. The invariant, audited here in process (sim::NeighbourAudit): every j
// within r of i at step t is in i's wait set and i reads j's pose of t. A fault-free run
// keeps the bits of the run in which every pose goes to everyone.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>

#include "flockmap/core/random.hpp"
#include "flockmap/protocol/locality.hpp"
#include "flockmap/scenario/scenario.hpp"
#include "flockmap/scenario/schedule.hpp"
#include "flockmap/sim/neighbour_audit.hpp"
#include "flockmap/sim/swarm.hpp"

using namespace flockmap;

namespace {

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

struct Run {
  sim::NeighbourAudit::Figures audit;
  sim::TopicCounts counts;
  std::vector<double> map;
  std::uint64_t writer_moves = 0, reader_moves = 0;
  long agent_steps = 0;
  bool stalled = false;
};

// `locality`: the scenario's plan (true) or every pose to everyone; `wait_reach` >= 0 takes
// the speed bound out of the agents' wait sets.
Run run(const scenario::Scenario& s, bool locality, double wait_reach = -1.0,
        const protocol::LocalityPlan* plan = nullptr) {
  sim::InProcessSwarm swarm(s);
  if (!locality) swarm.set_locality({});
  if (plan != nullptr) swarm.set_locality(*plan);
  if (wait_reach >= 0.0) swarm.set_wait_step_reach(wait_reach);
  sim::NeighbourAudit audit(swarm, s.agents.comm_range);
  bool stalled = false;
  try {
    swarm.run();
  } catch (const std::logic_error& e) {
    WARN("stalled: " << std::string(e.what()).substr(0, 300) << " ...");
    stalled = true;
  }
  Run r{audit.figures(), swarm.hub().counts(), swarm.monitor().global_map().estimate};
  r.stalled = stalled;
  if (locality) {
    for (core::AgentId a = 0; a < s.agents.count; ++a) {
      r.writer_moves += swarm.hub().ring(a).writer_moves();
      r.reader_moves += swarm.hub().ring(a).reader_moves();
    }
  }
  r.agent_steps = static_cast<long>(s.agents.count) * swarm.steps();
  return r;
}

double per_agent_step(std::uint64_t n, const Run& r) {
  return static_cast<double>(n) / static_cast<double>(r.agent_steps);
}

scenario::Scenario with_agents(int n, core::Step steps) {
  scenario::Scenario s = scenario::builtin_paper_scenario();
  scenario::Overrides o;
  o.agents = n;
  scenario::apply_overrides(s, o);
  s.steps = steps;
  return s;
}

}  // namespace

TEST_CASE("a reader is matched with every writer within reach - 2 hysteresis",
          "[protocol][locality]") {
  const auto plan = protocol::LocalityPlan::for_swarm(1.2, 0.036, 10);
  REQUIRE(plan.enabled());
  CHECK(plan.matched_within() == Approx(1.2 + 2 * 12 * 0.036));
  // Anchors anywhere within the hysteresis of their agents; agents within matched_within().
  core::Rng rng(7);
  auto uniform = [&](double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(rng.next_u64() >> 11) * 0x1.0p-53;
  };
  auto near = [&](core::Vec2 q, double h) {
    const double a = uniform(0, 2 * M_PI), d = h * std::sqrt(uniform(0, 1));
    return core::Vec2(q.x() + d * std::cos(a), q.y() + d * std::sin(a));
  };
  int far_pairs_read = 0;
  for (int k = 0; k < 20000; ++k) {
    const core::Vec2 qi(uniform(-50, 50), uniform(-50, 50));
    const double dist = uniform(0, plan.matched_within());
    const double a = uniform(0, 2 * M_PI);
    const core::Vec2 qj = qi + dist * core::Vec2(std::cos(a), std::sin(a));
    protocol::PoseRing reader(plan), writer(plan);
    reader.update(near(qi, plan.hysteresis));
    writer.update(near(qj, plan.hysteresis));
    reader.update(qi);  // within the hysteresis: the anchor stays
    writer.update(qj);
    INFO("reader at " << qi.transpose() << ", writer at " << qj.transpose());
    REQUIRE(reader.reads(writer.writer_tile()));
    // And it is local: a writer three reaches away is not read.
    protocol::PoseRing distant(plan);
    distant.update(qi + 3 * plan.reach * core::Vec2(std::cos(a), std::sin(a)));
    far_pairs_read += reader.reads(distant.writer_tile()) ? 1 : 0;
  }
  CHECK(far_pairs_read == 0);
  // The anchor moves only beyond the hysteresis.
  protocol::PoseRing ring(plan);
  ring.update({0.1, 0.1});
  for (int k = 1; k <= 100; ++k) ring.update({0.1 + 0.01 * k, 0.1});  // 1.0 in steps of 0.01
  CHECK(ring.writer_moves() + ring.reader_moves() >= 1);
  CHECK(ring.reader_moves() <= static_cast<std::uint64_t>(1.0 / plan.hysteresis) + 1);
  // No locality for an unbounded speed, nor for one so large that the ring would hold more
  // than kMaxRingTiles tiles (a million made billions: std::bad_alloc).
  CHECK_FALSE(protocol::LocalityPlan::for_swarm(1.2, INFINITY, 10).enabled());
  CHECK_FALSE(protocol::LocalityPlan::for_swarm(1.2, 1e6 * 0.02, 10).enabled());
  CHECK_FALSE(protocol::LocalityPlan::for_swarm(1.2, 0.4, 10).enabled());
  CHECK(protocol::LocalityPlan::for_swarm(1.2, 0.25, 10).enabled());
}

TEST_CASE("the paper scenario with neighbour-only poses: every neighbour read, the same bits",
          "[sim][locality]") {
  const scenario::Scenario s = scenario::builtin_paper_scenario();
  const Run local = run(s, true);
  const Run all = run(s, false);
  WARN("paper: " << per_agent_step(local.counts.pose_deliveries, local)
                 << " poses delivered per agent-step (every pose to everyone: "
                 << per_agent_step(all.counts.pose_deliveries, all) << "), "
                 << per_agent_step(local.audit.neighbours, local) << " neighbours; "
                 << local.counts.pose_rematched << " resent on rematch; tile changes: writers "
                 << local.writer_moves << ", readers " << local.reader_moves);
  REQUIRE_FALSE(local.stalled);
  REQUIRE_FALSE(all.stalled);
  CHECK(local.audit.barriers == static_cast<std::uint64_t>(local.agent_steps));
  CHECK(local.audit.violations == 0);
  CHECK(all.audit.violations == 0);
  CHECK(local.counts.iterate_unmatched == 0);
  CHECK(local.audit.neighbours == all.audit.neighbours);
  // Seven agents stay within one another's reach: neighbour-only poses change nothing here.
  CHECK(local.counts.pose_deliveries <= all.counts.pose_deliveries);
  CHECK(same_bits(local.map, all.map));
}

TEST_CASE("200 agents with neighbour-only poses: deliveries grow with the neighbourhood",
          "[sim][locality]") {
  const scenario::Scenario s = with_agents(200, 300);
  const Run local = run(s, true);
  const Run all = run(s, false);
  const double delivered = per_agent_step(local.counts.pose_deliveries, local);
  const double beacons = 199.0 / scenario::make_schedule(s).beacon_every;
  WARN("200 agents: " << delivered << " poses delivered per agent-step, of which beacons "
                      << beacons << " (every pose to everyone: "
                      << per_agent_step(all.counts.pose_deliveries, all) << "), "
                      << per_agent_step(local.audit.neighbours, local)
                      << " neighbours; tile changes: writers " << local.writer_moves
                      << ", readers " << local.reader_moves << "; resent on rematch "
                      << local.counts.pose_rematched);
  REQUIRE_FALSE(local.stalled);
  REQUIRE_FALSE(all.stalled);
  CHECK(local.audit.violations == 0);
  // Every iterate went to recipients whose tiles read its sender's (over DDS: a matched
  // reader), although the iterates go in the tiles too.
  CHECK(local.counts.iterate_unmatched == 0);
  CHECK(local.audit.neighbours == all.audit.neighbours);
  CHECK(delivered < 0.5 * 199);
  CHECK(same_bits(local.map, all.map));
  // The guarantee taken away (the wait set built as if no one moved): neighbours are missed.
  // Then two agents disagree on being neighbours, and the one that counts the other waits
  // for an iterate that, not naming it, never reaches it: the swarm stalls (nobody is
  // suspected). The audit counts what was missed up to there.
  const Run blind = run(s, true, 0.0);
  INFO("violations with the speed bound out of the wait sets: " << blind.audit.violations
       << (blind.stalled ? " (stalled)" : ""));
  CHECK(blind.audit.violations > 0);
  // And the tiles' guarantee taken away (a reader reads the tiles within r / 4 of its anchor,
  // not R): iterates named to neighbours that do not read the sender's tile.
  protocol::LocalityPlan narrow = scenario::make_locality(s);
  REQUIRE(narrow.enabled());
  narrow.reach = 0.25 * s.agents.comm_range;
  const Run short_sighted = run(s, true, -1.0, &narrow);
  INFO("iterates unmatched with readers of the tiles within r / 4: "
       << short_sighted.counts.iterate_unmatched << (short_sighted.stalled ? " (stalled)" : ""));
  CHECK(short_sighted.counts.iterate_unmatched > 0);
}
