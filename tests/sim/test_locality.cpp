// The bound that local waiting rests on (docs/LOCALITY.md), in process: no agent moves more
// than agents.max_speed dt in a step (its velocity is clamped, each clamp counted), so every
// agent within r of i at step t was within r + max_speed dt of i's position of t at step t-1,
// and the wait set built from the poses of t-1 holds every neighbour (LocalityAudit). And
// local waiting itself (AgentRunner): an agent that does not wait for the members the bound
// rules out computes the same bits as the lock-step (max_speed infinite: it waits for all).
#include <catch2/catch.hpp>

#include <cstring>
#include <limits>

#include "flockmap/monitor/locality_audit.hpp"
#include "flockmap/scenario/scenario.hpp"
#include "flockmap/sim/swarm.hpp"

using namespace flockmap;

namespace {

struct Audited {
  std::uint64_t violations = 0, waited = 0, others = 0, clamps = 0;
  std::vector<double> map;
  // What the agents' runners did (AgentRunner::distant, others): members' poses they did not
  // wait for, of all the others' poses of their steps.
  std::uint64_t not_waited = 0, member_poses = 0;
};

// `bound`: the audit's d (per step); negative: the scenario's max_speed dt.
Audited run(const scenario::Scenario& s, double bound = -1.0) {
  monitor::LocalityAudit audit(s.agents.comm_range, bound < 0 ? s.agents.max_speed * s.dt : bound);
  sim::InProcessSwarm swarm(s, {&audit});
  swarm.run();
  Audited a{audit.violations(), audit.waited(), audit.others(), 0,
            swarm.monitor().global_map().estimate};
  for (const auto& n : swarm.agents()) a.clamps += n->speed_clamps();
  for (const auto& r : swarm.agent_runners()) {
    a.not_waited += r->distant();
    a.member_poses += r->others();
  }
  return a;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

}  // namespace

TEST_CASE("the paper scenario never reaches the speed bound; every neighbour is in the wait set",
          "[sim][locality]") {
  const scenario::Scenario s = scenario::builtin_paper_scenario();
  const Audited a = run(s);
  WARN("paper: an agent would wait for "
       << 100.0 * static_cast<double>(a.waited) / static_cast<double>(a.others)
       << " % of the others");
  CHECK(a.clamps == 0);
  CHECK(a.violations == 0);
  CHECK(a.waited < a.others);
  // The agents waited locally; without the bound they wait for everyone (the lock-step), and
  // the map is the same, bit for bit.
  WARN("paper: the agents did not wait for " << a.not_waited << " of " << a.member_poses
                                             << " member poses");
  CHECK(a.not_waited > 0);
  scenario::Scenario unbounded = s;
  unbounded.agents.max_speed = std::numeric_limits<double>::infinity();
  const Audited lockstep = run(unbounded);
  CHECK(lockstep.not_waited == 0);
  CHECK(same_bits(lockstep.map, a.map));
  // (Built as if no one moved, d = 0, the audit finds no miss on this run either: no agent
  // came within range of another in one step by its own motion. The 200-agent case below
  // shows it catching the missing bound.)
}

TEST_CASE("200 agents: every neighbour is in the wait set, and the wait set is local",
          "[sim][locality]") {
  scenario::Scenario s = scenario::builtin_paper_scenario();
  scenario::Overrides o;
  o.agents = 200;
  scenario::apply_overrides(s, o);
  s.steps = 300;
  const Audited a = run(s);
  WARN("200 agents: " << a.clamps << " clamps; an agent would wait for "
                      << static_cast<double>(a.waited) / (300.0 * 200.0) << " of 199 others");
  CHECK(a.violations == 0);
  CHECK(static_cast<double>(a.waited) < 0.25 * static_cast<double>(a.others));
  // The runners went on without poses that had not come (those that had are read anyway),
  // and the map is the lock-step's.
  WARN("200 agents: the agents did not wait for " << a.not_waited << " of " << a.member_poses
                                                  << " member poses");
  CHECK(a.not_waited > 0);
  scenario::Scenario unbounded = s;
  unbounded.agents.max_speed = std::numeric_limits<double>::infinity();
  CHECK(same_bits(run(unbounded).map, a.map));
  // A bound that binds: clamped, yet no neighbour is missed.
  scenario::Scenario slow = s;
  slow.agents.max_speed = 0.3;
  const Audited b = run(slow);
  INFO("clamps at max_speed 0.3: " << b.clamps);
  CHECK(b.clamps > 0);
  CHECK(b.violations == 0);
  // The guarantee taken away (the wait set built as if no one moved): neighbours are missed.
  const std::uint64_t blind = run(s, 0.0).violations;
  INFO("violations without the speed bound in the wait set: " << blind);
  CHECK(blind > 0);
}
