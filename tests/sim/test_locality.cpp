// The bound that local waiting rests on (docs/LOCALITY.md), in process: no agent moves more
// than agents.max_speed dt in a step (its velocity is clamped, each clamp counted), so every
// agent within r of i at step t was within r + max_speed dt of i's position of t at step t-1,
// and the wait set built from the poses of t-1 holds every neighbour (LocalityAudit). And
// local waiting itself (AgentRunner): an agent that does not wait for the members the bound
// rules out computes the same bits as the lock-step (max_speed infinite: it waits for all).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstring>
#include <limits>
#include <queue>
#include <sstream>

#include "flockmap/core/graph.hpp"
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

// The poses of one step, as the monitor took them.
class PosesAt final : public monitor::StepSink {
 public:
  explicit PosesAt(core::Step step) : step_(step) {}
  void on_step(const std::vector<protocol::Pose>& poses, const protocol::LeaderState& /*leader*/,
               const monitor::SeriesRow& row) override {
    if (row.step == step_) poses_ = poses;
  }
  const std::vector<protocol::Pose>& poses() const { return poses_; }

 private:
  core::Step step_;
  std::vector<protocol::Pose> poses_;
};

// Hops from `from` in the neighbour graph of `poses` (-1: not connected).
std::vector<int> hops_from(const std::vector<protocol::Pose>& poses, core::AgentId from, double r) {
  std::vector<core::Vec2> q;
  for (const auto& p : poses) q.push_back(p.q);
  const auto adjacency = core::neighbour_sets(q, r);
  std::vector<int> hops(poses.size(), -1);
  std::queue<int> next;
  hops[static_cast<std::size_t>(from)] = 0;
  next.push(from);
  while (!next.empty()) {
    const int i = next.front();
    next.pop();
    for (int j : adjacency[static_cast<std::size_t>(i)]) {
      if (hops[static_cast<std::size_t>(j)] < 0) {
        hops[static_cast<std::size_t>(j)] = hops[static_cast<std::size_t>(i)] + 1;
        next.push(j);
      }
    }
  }
  return hops;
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

TEST_CASE("a stall stays local: an agent h hops from a paused one goes on to h - L steps ahead",
          "[sim][locality]") {
  // 50 agents, L = 2 consensus rounds a step. Agent `edge` (the farthest from the flock's
  // centre) stops at step 200 for 300 passes, too short for anyone to suspect it. Each of
  // its neighbours waits for its iterate of the round it stopped in; each of theirs for
  // theirs one round later: the stall spreads one hop per round, so an agent h hops away
  // stops L rounds a step later, h - L steps ahead (0 within L hops). The lock-step stops
  // everyone at the next step's barrier. Either way the map is the one without the pause,
  // bit for bit.
  scenario::Scenario s = scenario::builtin_paper_scenario();
  scenario::Overrides o;
  o.agents = 50;
  scenario::apply_overrides(s, o);
  s.steps = 300;
  s.consensus_iterations = 2;
  const core::Step t0 = 200;
  const int L = s.consensus_iterations;
  PosesAt before(t0 - 1);
  std::vector<double> clean;
  {
    sim::InProcessSwarm swarm(s, {&before});
    swarm.run();
    clean = swarm.monitor().global_map().estimate;
  }
  REQUIRE(before.poses().size() == 50);
  core::Vec2 centre = core::Vec2::Zero();
  for (const auto& p : before.poses()) centre += p.q / 50.0;
  const auto edge = std::max_element(before.poses().begin(), before.poses().end(),
                                     [&](const protocol::Pose& a, const protocol::Pose& b) {
                                       return (a.q - centre).norm() < (b.q - centre).norm();
                                     })->agent;
  const std::vector<int> hops = hops_from(before.poses(), edge, s.agents.comm_range);

  auto leads = [&](const scenario::Scenario& sc) {
    sim::InProcessSwarm swarm(sc);
    swarm.leader().set_lookahead(64);  // the informed agents do not wait for the leader here
    swarm.set_detect_passes(10000);    // nobody suspects the paused agent
    sim::Fault pause;
    pause.kind = sim::Fault::Kind::pause;
    pause.agent = edge;
    pause.step = t0;
    pause.passes = 300;
    swarm.add_fault(pause);
    swarm.run_until(t0 - 5);
    swarm.run_passes(280);  // the pause has not ended yet
    const auto& runners = swarm.agent_runners();
    const core::Step stopped = runners[static_cast<std::size_t>(edge)]->step();
    std::vector<core::Step> lead;
    for (const auto& r : runners) lead.push_back(r->step() - stopped);
    swarm.run();
    CHECK(same_bits(swarm.monitor().global_map().estimate, clean));
    return std::make_pair(stopped, lead);
  };

  const auto [stopped, lead] = leads(s);
  CHECK(stopped == t0);
  int farthest = 0;
  std::ostringstream shown;
  for (std::size_t i = 0; i < lead.size(); ++i) {
    shown << " " << hops[i] << ":" << lead[i];
    farthest = std::max(farthest, hops[i]);
  }
  WARN("hops:lead of each agent (L = " << L << "):" << shown.str());
  for (std::size_t i = 0; i < lead.size(); ++i) {
    INFO("agent " << i << ", " << hops[i] << " hops from the paused agent " << edge);
    REQUIRE(hops[i] >= 0);  // one flock
    CHECK(lead[i] == std::max(0, hops[i] - L));
  }
  CHECK(farthest - L >= 5);  // and some went well ahead

  scenario::Scenario lockstep = s;
  lockstep.agents.max_speed = std::numeric_limits<double>::infinity();
  const auto [stopped_too, lead_too] = leads(lockstep);
  CHECK(stopped_too == t0);
  // The lock-step: those out of the stalled rounds finish step 200 and wait at the barrier of
  // 201 for everyone's pose, the paused agent's too.
  for (std::size_t i = 0; i < lead_too.size(); ++i) {
    INFO("agent " << i << ", " << hops[i] << " hops from the paused agent " << edge);
    CHECK(lead_too[i] == std::min(1, std::max(0, hops[i] - L)));
  }
}
