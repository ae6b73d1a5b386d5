// Agreed membership under faults, in process: the in-memory hub's seeded, deterministic
// faults (an agent lost at a step, paused and answering again, joining late, a link cut or
// delayed, a partition that heals, an informed role revoked), and the map that the swarm
// still builds.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>
#include <tuple>
#include <vector>

#include "flockmap/scenario/scenario.hpp"
#include "flockmap/sim/swarm.hpp"

using namespace flockmap;

namespace {

// Counts, over a run, the (agent, step) pairs at which the leader and the agent disagreed on
// whether the agent was informed: the leader's informed set of step s - 1 (its LeaderState)
// against the flag of the agent's pose of step s (it followed a command at step s - 1), for
// every agent whose pose of step s the monitor took.
class RoleAgreement final : public monitor::StepSink {
 public:
  void on_step(const std::vector<protocol::Pose>& poses, const protocol::LeaderState& leader,
               const monitor::SeriesRow& /*row*/) override {
    if (started_) {
      for (const protocol::Pose& p : poses) {
        const bool chosen = std::binary_search(previous_.begin(), previous_.end(), p.agent);
        disagreements += chosen != p.informed ? 1 : 0;
      }
    }
    previous_ = leader.informed;
    started_ = true;
  }
  int disagreements = 0;

 private:
  std::vector<core::AgentId> previous_;
  bool started_ = false;
};

struct Outcome {
  monitor::RunSummary summary;
  std::vector<double> estimate;  ///< the global map
  std::uint64_t late = 0, conflicts = 0;
  int joins = 0;
  core::Step steps_out = 0;
  int replacements = 0, revocations = 0;
  int role_disagreements = 0;    ///< see RoleAgreement
  std::uint64_t late_roles = 0;  ///< handovers learned too late by the agents concerned
  std::vector<bool> informed_at_end;
  long passes = 0;
  /// Samples lost on cut links.
  std::uint64_t dropped = 0;
  /// Agents that any endpoint saw leave or join; that the leader or the monitor saw.
  std::set<core::AgentId> changed, changed_by_observers;
  std::vector<int> joins_by_agent, yields_by_agent;
  std::vector<core::Step> steps_alone_by_agent;
  /// (agent, member, step): members an agent went on without that answered and stayed.
  std::vector<std::tuple<core::AgentId, core::AgentId, core::Step>> went_without;
  /// Each agent's members at its last step.
  std::vector<std::vector<core::AgentId>> last_members;
  /// Per cell: the agent the map took its estimate from; the centralised fusion; the truth.
  std::vector<core::AgentId> source;
  std::vector<double> centralised, truth;
  /// Samples the monitor went on without, unagreed.
  std::vector<monitor::Gap> gaps;
};

Outcome run(const scenario::Scenario& s, const std::vector<sim::Fault>& faults) {
  RoleAgreement roles;
  sim::InProcessSwarm swarm(s, {&roles});
  for (const auto& f : faults) swarm.add_fault(f);
  swarm.run();
  Outcome o;
  o.summary = swarm.monitor().summary();
  o.estimate = swarm.monitor().global_map().estimate;
  for (const auto& r : swarm.agent_runners()) {
    o.late += r->membership().late();
    o.conflicts += r->membership().conflicts();
    o.joins += r->joins();
    o.steps_out += r->steps_out();
  }
  o.late += swarm.leader().membership().late() + swarm.monitor_runner().membership().late();
  o.replacements = swarm.leader().replacements();
  o.revocations = swarm.leader().revocations();
  o.role_disagreements = roles.disagreements;
  for (const auto& r : swarm.agent_runners()) o.late_roles += r->handovers().late();
  for (const auto& a : swarm.agents()) o.informed_at_end.push_back(a->informed());
  o.passes = swarm.passes();
  o.dropped = swarm.hub().dropped();
  auto note = [&](const protocol::Membership& m) {
    for (const protocol::ViewChange& c : m.history()) o.changed.insert(c.agent);
  };
  for (const auto& r : swarm.agent_runners()) {
    note(r->membership());
    o.joins_by_agent.push_back(r->joins());
    o.yields_by_agent.push_back(r->rival_yields());
    o.steps_alone_by_agent.push_back(r->steps_alone());
    for (const auto& w : r->went_without()) {
      o.went_without.emplace_back(static_cast<core::AgentId>(o.steps_alone_by_agent.size() - 1),
                                  w.agent, w.step);
    }
    o.last_members.push_back(r->members());
  }
  const std::set<core::AgentId> by_agents = o.changed;
  o.changed.clear();
  note(swarm.leader().membership());
  note(swarm.monitor_runner().membership());
  o.changed_by_observers = o.changed;
  o.changed.insert(by_agents.begin(), by_agents.end());
  o.source = swarm.monitor().global_map().source;
  o.centralised = swarm.monitor().centralized_estimate();
  o.truth = swarm.monitor().truth();
  o.gaps = swarm.monitor_runner().gaps();
  return o;
}

// The rmse of the map and of the centralised fusion over the cells whose estimate came from
// one of `agents`.
std::pair<double, double> rmse_of_cells_from(const Outcome& o,
                                             const std::set<core::AgentId>& agents) {
  double map = 0.0, centralised = 0.0;
  int n = 0;
  for (std::size_t k = 0; k < o.truth.size(); ++k) {
    if (agents.count(o.source[k]) == 0) continue;
    map += (o.estimate[k] - o.truth[k]) * (o.estimate[k] - o.truth[k]);
    centralised += (o.centralised[k] - o.truth[k]) * (o.centralised[k] - o.truth[k]);
    ++n;
  }
  return {std::sqrt(map / n), std::sqrt(centralised / n)};
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// The map is complete and as good as the centralised fusion of the same cells.
void check_map(const Outcome& o, const Outcome& clean, double rmse_factor) {
  WARN("figures: coverage " << o.summary.coverage << " (fault-free " << clean.summary.coverage
                            << "), rmse " << o.summary.rmse << " vs centralised "
                            << o.summary.centralized_rmse << " (ratio "
                            << o.summary.rmse / o.summary.centralized_rmse << ")");
  INFO("coverage " << o.summary.coverage << " (fault-free " << clean.summary.coverage << "), rmse "
                   << o.summary.rmse << " vs centralised " << o.summary.centralized_rmse);
  CHECK(o.summary.coverage >= clean.summary.coverage - 0.02);
  CHECK(o.summary.rmse <= rmse_factor * o.summary.centralized_rmse);
  CHECK(o.late == 0);
  CHECK(o.conflicts == 0);
  CHECK(o.gaps.empty());
}

scenario::Scenario paper() { return scenario::builtin_paper_scenario(); }

sim::Fault fault(sim::Fault::Kind kind, core::AgentId agent, core::Step step, int passes = 0) {
  sim::Fault f;
  f.kind = kind;
  f.agent = agent;
  f.step = step;
  f.passes = passes;
  return f;
}

sim::Fault link(sim::Fault::Kind kind, core::AgentId a, core::AgentId b, core::Step step,
                int passes, int hold = 0) {
  sim::Fault f = fault(kind, a, step, passes);
  f.peer = b;
  f.hold = hold;
  return f;
}

}  // namespace

TEST_CASE("without faults the membership never changes and nothing is late", "[sim][faults]") {
  const Outcome o = run(paper(), {});
  CHECK(o.late == 0);
  CHECK(o.conflicts == 0);
  CHECK(o.joins == 0);
  CHECK(o.replacements == 0);
  CHECK(o.role_disagreements == 0);
}

TEST_CASE("an agent lost at a step leaves at one agreed step; the map is complete",
          "[sim][faults]") {
  const scenario::Scenario s = paper();
  const Outcome clean = run(s, {});
  sim::InProcessSwarm probe(s);
  probe.run();
  const auto& informed = probe.leader().informed();
  core::AgentId uninformed = 0;
  while (std::count(informed.begin(), informed.end(), uninformed) > 0) ++uninformed;
  const Outcome lost = run(s, {fault(sim::Fault::Kind::crash, uninformed, 1200, 0)});
  check_map(lost, clean, 1.05);
  CHECK(lost.replacements == 0);
  // Seeded and deterministic: the same fault gives the same bits.
  const Outcome again = run(s, {fault(sim::Fault::Kind::crash, uninformed, 1200, 0)});
  CHECK(same_bits(lost.estimate, again.estimate));
  CHECK_FALSE(same_bits(lost.estimate, clean.estimate));
}

TEST_CASE("the monitor goes without an agent's samples only once the swarm agreed it left",
          "[sim][faults]") {
  scenario::Scenario s = paper();
  s.steps = 600;
  const Outcome clean = run(s, {});
  CHECK(clean.gaps.empty());
  sim::InProcessSwarm probe(s);
  probe.run();
  const auto& informed = probe.leader().informed();
  core::AgentId uninformed = 0;
  while (std::count(informed.begin(), informed.end(), uninformed) > 0) ++uninformed;
  // Lost before its pose of step 597: the others suspect it at that barrier and propose that
  // it leave at 600; their poses of 598 and 599 carry that to the monitor, which then waits
  // no longer (before it had waited, it had skipped the suspect silently).
  const Outcome agreed = run(s, {fault(sim::Fault::Kind::crash, uninformed, 597)});
  CHECK(agreed.gaps.empty());
  CHECK(agreed.summary.coverage >= clean.summary.coverage - 0.02);
  // Lost before its pose of the last step: no pose after it can announce the leave, so the
  // monitor waits, gives up on it (as over DDS after its timeout) and says so: one gap, of
  // that agent at that step (its pose, the rest of that step's samples never looked for).
  const Outcome unagreed = run(s, {fault(sim::Fault::Kind::crash, uninformed, 599)});
  REQUIRE(unagreed.gaps.size() == 1);
  CHECK(unagreed.gaps[0].agent == uninformed);
  CHECK(unagreed.gaps[0].first == 599);
  CHECK(unagreed.gaps[0].last == 599);
  CHECK(unagreed.gaps[0].samples == 1);
}

TEST_CASE("an informed agent lost is replaced at the agreed step", "[sim][faults]") {
  const scenario::Scenario s = paper();
  const Outcome clean = run(s, {});
  sim::InProcessSwarm probe(s);
  probe.run();
  const core::AgentId informed = probe.leader().informed().front();
  const Outcome lost = run(s, {fault(sim::Fault::Kind::crash, informed, 1500, 0)});
  check_map(lost, clean, 1.05);
  CHECK(lost.replacements == 1);
  // Handed over at an agreed step: the replacement takes the role when the leader says so.
  CHECK(lost.role_disagreements == 0);
  CHECK(lost.late_roles == 0);
  INFO("tracking error mean " << lost.summary.tracking_error_mean << " vs "
                              << clean.summary.tracking_error_mean);
  CHECK(lost.summary.tracking_error_mean < 2.0 * clean.summary.tracking_error_mean);
}

TEST_CASE("a paused agent that the others dropped rejoins at an agreed step", "[sim][faults]") {
  const scenario::Scenario s = paper();
  const Outcome clean = run(s, {});
  // 400 passes: far longer than the failure detector's 20, so the others drop it and go on.
  const Outcome paused = run(s, {fault(sim::Fault::Kind::pause, 4, 1000, 400)});
  check_map(paused, clean, 1.05);
  CHECK(paused.joins == 1);
  INFO("steps out " << paused.steps_out);
  CHECK(paused.steps_out > 0);
  const Outcome again = run(s, {fault(sim::Fault::Kind::pause, 4, 1000, 400)});
  CHECK(same_bits(paused.estimate, again.estimate));

  // A pause shorter than the failure detector is only a wait: nothing changes at all.
  const Outcome brief = run(s, {fault(sim::Fault::Kind::pause, 4, 1000, 5)});
  CHECK(brief.joins == 0);
  CHECK(same_bits(brief.estimate, clean.estimate));
}

TEST_CASE("an agent started into a running swarm is admitted and its estimates reach the map",
          "[sim][faults]") {
  scenario::Scenario s = paper();
  s.agents.capacity = s.agents.count + 1;
  const Outcome clean = run(s, {});
  const core::AgentId late = s.agents.count;
  // Put down beside agent 0 where the flock is at step 1500.
  sim::InProcessSwarm probe(s);
  probe.run_until(1500);
  const core::Vec2 beside = probe.agents()[0]->kinematics().q + core::Vec2(0.3, 0.0);
  sim::InProcessSwarm swarm(s);
  sim::Fault join = fault(sim::Fault::Kind::join, late, 1500);
  join.at = beside;
  swarm.add_fault(join);
  swarm.run();
  const auto& runner = *swarm.agent_runners()[static_cast<std::size_t>(late)];
  CHECK(runner.joins() == 1);
  CHECK(runner.finished());
  CHECK(runner.membership().conflicts() == 0);
  // The monitor counted it among the members of the last step.
  CHECK(swarm.monitor().summary().coverage >= clean.summary.coverage - 0.02);
  CHECK(swarm.monitor_runner().last_row().members == s.agents.count + 1);
  const auto& fused = swarm.agents()[static_cast<std::size_t>(late)]->fusion();
  CHECK_FALSE(fused.known_cells().empty());
  CHECK(swarm.monitor().summary().rmse <= 1.05 * swarm.monitor().summary().centralized_rmse);
}

TEST_CASE("a paused agent rejoins also when samples are delayed and reordered",
          "[sim][faults]") {
  const scenario::Scenario s = paper();
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    sim::InProcessSwarm swarm(s);
    swarm.hub().enable_jitter(seed);
    swarm.shuffle_poll_order(seed + 100);
    swarm.add_fault(fault(sim::Fault::Kind::pause, 4, 1000, 400));
    swarm.run();
    std::uint64_t late = 0, conflicts = 0;
    int joins = 0;
    for (const auto& r : swarm.agent_runners()) {
      late += r->membership().late();
      conflicts += r->membership().conflicts();
      joins += r->joins();
    }
    INFO("seed " << seed);
    CHECK(late == 0);
    CHECK(conflicts == 0);
    CHECK(joins == 1);
  }
}

TEST_CASE("a cut link is suspected by its two ends only, and what it dropped stays lost",
          "[sim][faults]") {
  sim::InMemoryHub hub(3);
  for (int e : {0, 1, 2, sim::InMemoryHub::kObserver}) hub.watch(e);
  hub.set_detect_passes(5);
  auto pose = [](core::AgentId a, core::Step s) {
    protocol::Pose p;
    p.agent = a;
    p.step = s;
    return p;
  };
  hub.cut(0, 1, 10);
  hub.agent(0).publish(pose(0, 0));
  hub.tick();
  // Held, as a reliable writer holds what its reader has not acknowledged.
  CHECK(hub.agent(1).pose(0, 0) == nullptr);
  CHECK(hub.agent(2).pose(0, 0) != nullptr);
  CHECK(hub.agent(0).pose(0, 0) != nullptr);  // its own
  CHECK(hub.observer().pose(0, 0) != nullptr);
  for (int i = 0; i < 4; ++i) hub.tick();
  // Detected: the two ends suspect each other, no one else suspects either.
  CHECK(hub.agent(0).suspected(1));
  CHECK(hub.agent(1).suspected(0));
  CHECK_FALSE(hub.agent(2).suspected(0));
  CHECK_FALSE(hub.agent(2).suspected(1));
  CHECK_FALSE(hub.observer().suspected(0));
  hub.agent(1).publish(pose(1, 0));
  CHECK(hub.dropped() == 2);  // the held pose, and this one
  for (int i = 0; i < 5; ++i) hub.tick();
  // Healed: deliveries again, and what was dropped does not come back.
  CHECK_FALSE(hub.changes_pending());
  CHECK(hub.agent(1).pose(0, 0) == nullptr);
  CHECK(hub.agent(0).pose(1, 0) == nullptr);
  hub.agent(0).publish(pose(0, 1));
  CHECK(hub.agent(1).pose(0, 1) != nullptr);
  CHECK(hub.agent(1).latest_pose(0)->step == 1);
  // Each end still suspects the other while it may need what was dropped (a pose of step 0),
  // or it would wait for it for ever; not once it is past that step.
  CHECK(hub.agent(0).suspected(1));
  CHECK(hub.agent(1).suspected(0));
  hub.agent(0).release_before(1);
  CHECK_FALSE(hub.agent(0).suspected(1));
  CHECK(hub.agent(1).suspected(0));
  hub.agent(1).release_before(1);
  CHECK_FALSE(hub.agent(1).suspected(0));

  // A cut shorter than the detector is only a delay: what it held comes at the heal.
  hub.cut(0, 1, 3);
  hub.agent(0).publish(pose(0, 2));
  hub.tick();
  CHECK(hub.agent(1).pose(0, 2) == nullptr);
  hub.tick();
  CHECK(hub.tick() == 1);
  CHECK(hub.agent(1).pose(0, 2) != nullptr);
  CHECK_FALSE(hub.agent(1).suspected(0));
}

TEST_CASE("a cut link makes its ends drop one another; they rejoin and the map is complete",
          "[sim][faults]") {
  const scenario::Scenario s = paper();
  const Outcome clean = run(s, {});
  // Uninformed agents 2 and 3 lose the link between them at agent 2's step 1000, for 400
  // passes (the swarm takes about 2.4 passes a step: some 170 steps); the detector takes 20.
  // Each proposes that the other leave; whoever learns first that it is leaving goes, and
  // asks to join again; while the cut lasts, the one that comes back is dropped again.
  const sim::Fault cut = link(sim::Fault::Kind::cut, 2, 3, 1000, 400);
  const Outcome o = run(s, {cut});
  check_map(o, clean, 1.05);
  INFO("joins " << o.joins << ", steps out " << o.steps_out << ", samples dropped " << o.dropped);
  CHECK(o.joins >= 1);
  CHECK(o.dropped > 0);
  // Only the two ends were ever dropped: no one else suspected them, nor them anyone else.
  CHECK(o.changed == std::set<core::AgentId>{2, 3});
  CHECK(o.replacements == 0);
  const Outcome again = run(s, {cut});
  CHECK(same_bits(o.estimate, again.estimate));
  CHECK_FALSE(same_bits(o.estimate, clean.estimate));

  // A cut shorter than the detector is only a wait: the held samples come at the heal, and
  // nothing changes at all.
  const Outcome brief = run(s, {link(sim::Fault::Kind::cut, 2, 3, 1000, 10)});
  CHECK(brief.changed.empty());
  CHECK(brief.dropped == 0);
  CHECK(same_bits(brief.estimate, clean.estimate));
}

TEST_CASE("a link cut one way is suspected only by the end that no longer hears",
          "[sim][faults]") {
  sim::InMemoryHub hub(3);
  for (int e : {0, 1, 2, sim::InMemoryHub::kObserver}) hub.watch(e);
  hub.set_detect_passes(5);
  auto pose = [](core::AgentId a, core::Step s) {
    protocol::Pose p;
    p.agent = a;
    p.step = s;
    return p;
  };
  hub.cut_one_way(0, 1, 10);
  hub.agent(0).publish(pose(0, 0));
  hub.agent(1).publish(pose(1, 0));
  hub.tick();
  CHECK(hub.agent(1).pose(0, 0) == nullptr);  // held
  CHECK(hub.agent(0).pose(1, 0) != nullptr);  // the other way is sound
  CHECK(hub.agent(2).pose(0, 0) != nullptr);
  for (int i = 0; i < 4; ++i) hub.tick();
  CHECK(hub.agent(1).suspected(0));
  CHECK_FALSE(hub.agent(0).suspected(1));
  CHECK_FALSE(hub.agent(2).suspected(0));
  CHECK(hub.dropped() == 1);
  hub.agent(1).publish(pose(1, 1));
  CHECK(hub.agent(0).pose(1, 1) != nullptr);
  for (int i = 0; i < 5; ++i) hub.tick();
  CHECK_FALSE(hub.changes_pending());
  hub.agent(0).publish(pose(0, 1));
  CHECK(hub.agent(1).pose(0, 1) != nullptr);
}

TEST_CASE("a link cut one way: the end that hears is told at once that it was left out",
          "[sim][faults]") {
  const scenario::Scenario s = paper();
  const Outcome clean = run(s, {});
  // Once agent 2 has sent its pose of step 999, for 400 passes, nothing it sends reaches agent
  // 3, while 3's samples reach 2. At the sensing step 1000, 3 suspects 2, goes on without its
  // pose and proposes that it leave; 2, which holds 3's pose and counts 3 as a neighbour,
  // waits for 3's iterates, which name only 3's neighbours. Unless 3 tells it that it was
  // left out (Iterate::without), 2 waits for good, and the neighbours of 2 wait for 2 (3's
  // own neighbours among them): measured before Iterate::without, the swarm stalled at step
  // 1000 (agent 2 in round 0 waiting for 3, the others in rounds 1 to 3), which over DDS only
  // a timeout ends, by dropping 3 as well.
  const sim::Fault cut = link(sim::Fault::Kind::cut_one_way, 2, 3, 999, 400);
  const Outcome o = run(s, {cut});
  check_map(o, clean, 1.05);
  INFO("joins " << o.joins << ", steps out " << o.steps_out << ", samples dropped " << o.dropped);
  CHECK(o.dropped > 0);
  CHECK(o.joins >= 1);
  // Only agent 2, whose samples were lost, was ever dropped: agent 3 was never suspected.
  CHECK(o.changed == std::set<core::AgentId>{2});
  CHECK(o.replacements == 0);
  const Outcome again = run(s, {cut});
  CHECK(same_bits(o.estimate, again.estimate));
  CHECK_FALSE(same_bits(o.estimate, clean.estimate));
}

TEST_CASE("a delayed link only slows the swarm down: the same bits as without it",
          "[sim][faults]") {
  const scenario::Scenario s = paper();
  const Outcome clean = run(s, {});
  // Every sample between agents 2 and 3 held 8 passes (less than the detector's 20), from
  // step 1000 for 400 passes: a slow link, not a dead one.
  const Outcome o = run(s, {link(sim::Fault::Kind::delay, 2, 3, 1000, 400, 8)});
  INFO("passes " << o.passes << " (fault-free " << clean.passes << ")");
  CHECK(o.passes > clean.passes);  // the delay was there: the swarm waited for it
  CHECK(o.changed.empty());
  CHECK(o.late == 0);
  CHECK(o.conflicts == 0);
  CHECK(o.dropped == 0);
  CHECK(same_bits(o.estimate, clean.estimate));
}

TEST_CASE("a peer only late past the detector: gone on without, kept, and the run says so",
          "[sim][faults]") {
  const scenario::Scenario s = paper();
  const Outcome clean = run(s, {});
  // What agents 2 and 3 send each other from agent 2's step 1000 on, for 3 passes, is held
  // 30 passes, longer than the detector's 20: each times out on the other, goes on without
  // it, and proposes that it leave; the held samples then come, and each takes its proposal
  // back before it went out (a peer that answered again). Over DDS this is a peer timeout on
  // a peer that was only late (measured: 50 agents on 2 cores, poses of step 0 that came
  // 0.3 to 8.5 s after the 30 s timeout on them had fired). The swarm loses no one, but the two
  // computed a step without each other: the map is not the lock-step one, and the run must
  // say so (went_without), not pass for a fault-free run.
  const Outcome o = run(s, {link(sim::Fault::Kind::delay, 2, 3, 1000, 3, 30)});
  CHECK(o.changed.empty());
  CHECK(o.dropped == 0);
  CHECK(o.gaps.empty());
  for (const auto& m : o.last_members) CHECK(m == std::vector<core::AgentId>{0, 1, 2, 3, 4, 5, 6});
  CHECK_FALSE(same_bits(o.estimate, clean.estimate));
  REQUIRE_FALSE(o.went_without.empty());
  for (const auto& [agent, without, step] : o.went_without) {
    INFO("agent " << agent << " went on without " << without << " at step " << step);
    CHECK(((agent == 2 && without == 3) || (agent == 3 && without == 2)));
    CHECK(step >= 1000);
    CHECK(step <= 1002);
  }
  // Held less than the detector: a wait only, nothing gone without.
  const Outcome wait = run(s, {link(sim::Fault::Kind::delay, 2, 3, 1000, 3, 15)});
  CHECK(wait.went_without.empty());
  CHECK(same_bits(wait.estimate, clean.estimate));
  // Fault-free: no one goes on without anyone.
  CHECK(clean.went_without.empty());
}

sim::Fault partition(core::Step step, int passes, std::vector<core::AgentId> group) {
  sim::Fault f = fault(sim::Fault::Kind::partition, 0, step, passes);
  f.group = std::move(group);
  return f;
}

TEST_CASE("a partition that heals: the smaller side gives way and rejoins; the map is complete",
          "[sim][faults]") {
  const scenario::Scenario s = paper();
  const Outcome clean = run(s, {});
  // Uninformed agents 2 and 3 hear only each other from step 1500 for 400 passes; the leader,
  // the monitor and agents 0, 1, 4, 5, 6 only each other. Each side drops the other (their
  // views differ for the whole partition: the rule's assumption does not hold, since every
  // holder of a change is on the other side). When it heals, 2 and 3 see poses of a larger
  // view without them (Membership::prevails), leave and join the majority's swarm.
  const sim::Fault split = partition(1500, 400, {2, 3});
  const Outcome o = run(s, {split});
  const double ratio = o.summary.rmse / o.summary.centralized_rmse;
  // The ratio (0.993 here, fault-free 0.9998) is below 1: the centralised fusion is that of
  // the measurements that reached the monitor, and those of 2 and 3 during the partition did
  // not (the monitor is on the other side); 2 and 3 fused them into their own maps, which
  // did reach it after the heal. So on the cells whose estimate comes from 2 or 3 the map is
  // better than the baseline, and elsewhere the two agree (checked below). Both are worse
  // than without the partition (0.066 against 0.048): cut off from the informed agents, 2
  // and 3 went on in a straight line and never found the flock again (no force reaches
  // beyond the communication range), so five agents swept the rest of the field.
  WARN("partition and heal: rmse " << o.summary.rmse << " vs centralised "
                                   << o.summary.centralized_rmse << ", ratio " << ratio
                                   << " (fault-free rmse " << clean.summary.rmse << ")");
  check_map(o, clean, 1.05);
  const auto [map_from_group, centralised_from_group] = rmse_of_cells_from(o, {2, 3});
  const auto [map_from_rest, centralised_from_rest] = rmse_of_cells_from(o, {0, 1, 4, 5, 6});
  INFO("cells from 2 and 3: map " << map_from_group << ", centralised " << centralised_from_group);
  INFO("cells from the others: map " << map_from_rest << ", centralised " << centralised_from_rest);
  CHECK(map_from_group < centralised_from_group);
  CHECK(map_from_rest <= 1.01 * centralised_from_rest);
  // late and conflicts (checked above) stay 0 here although the two sides disagreed: no
  // endpoint compares views with, or learns changes from, the other side while it lasts. What
  // shows the disagreement, and its end, is this: the leader and the monitor only ever saw 2
  // and 3 go and come back; 2 and 3 each gave way once; every agent ends with all seven.
  CHECK(o.changed_by_observers == std::set<core::AgentId>{2, 3});
  CHECK(o.yields_by_agent == std::vector<int>{0, 0, 1, 1, 0, 0, 0});
  CHECK(o.joins_by_agent == std::vector<int>{0, 0, 1, 1, 0, 0, 0});
  for (const auto& m : o.last_members) {
    CHECK(m == std::vector<core::AgentId>{0, 1, 2, 3, 4, 5, 6});
  }
  const Outcome again = run(s, {split});
  CHECK(same_bits(o.estimate, again.estimate));
}

TEST_CASE("a partition that heals while the leaves are pending, or before anyone suspects",
          "[sim][faults]") {
  const scenario::Scenario s = paper();
  const Outcome clean = run(s, {});
  // 30 passes: suspected after 20, healed before the leaves both sides proposed take effect.
  // The proposals that went out before the heal then reach everyone, so every endpoint drops
  // the same agents and they rejoin one by one; nothing late, no conflict. Which side's go
  // out first is a matter of timing (a pose goes out only once the step's consensus rounds
  // are done): here the smaller side's, so the larger side's agents leave and rejoin, and
  // agents 2 and 3 are never dropped. Their samples of the steps the partition cut off
  // from the monitor are then gone for good (the hub drops what a cut link carries; DDS
  // would repair them from its history): the monitor gives up on them and says so, a gap
  // of agents 2 and 3 only, within the partition's steps.
  const Outcome crossed = run(s, {partition(1500, 30, {2, 3})});
  {
    Outcome without_gaps = crossed;
    without_gaps.gaps.clear();
    check_map(without_gaps, clean, 1.05);
  }
  for (const monitor::Gap& g : crossed.gaps) {
    INFO("gap of agent " << g.agent << " at steps " << g.first << "-" << g.last);
    CHECK((g.agent == 2 || g.agent == 3));
    CHECK(g.first >= 1500);
    CHECK(g.last <= 1500 + 30);
  }
  CHECK(crossed.changed == crossed.changed_by_observers);
  CHECK(std::count(crossed.yields_by_agent.begin(), crossed.yields_by_agent.end(), 0) == 7);
  for (const auto& m : crossed.last_members) {
    CHECK(m == std::vector<core::AgentId>{0, 1, 2, 3, 4, 5, 6});
  }
  // An informed agent on the smaller side waits for the leader's command that was lost (it
  // does not suspect the leader); when the partition heals it gives way, the leader having
  // replaced it meanwhile.
  const Outcome informed = run(s, {partition(1200, 400, {4})});
  check_map(informed, clean, 1.05);
  CHECK(informed.replacements == 1);
  CHECK(informed.yields_by_agent[4] == 1);
  for (const auto& m : informed.last_members) {
    CHECK(m == std::vector<core::AgentId>{0, 1, 2, 3, 4, 5, 6});
  }
  // Shorter than the detector: only a wait, nothing changes at all.
  const Outcome brief = run(s, {partition(1500, 15, {2, 3})});
  CHECK(brief.changed.empty());
  CHECK(same_bits(brief.estimate, clean.estimate));
}

TEST_CASE("an agent that suspects every other member waits instead of going on alone",
          "[sim][faults]") {
  const scenario::Scenario s = paper();
  const Outcome clean = run(s, {});
  // Uninformed agent 2 cut off from everyone (the leader and the monitor too) at step 1500
  // for 400 passes, as a paused process finds itself on waking: every lease it held ran out.
  // It waits (steps_alone) rather than run ahead alone; the others drop it; at the heal it
  // sees that they did (or that their view without it prevails over its own, which has
  // dropped its neighbours in its rounds), leaves and joins again. Going on alone, it ran
  // to the last step within one poll: nothing it waited for was left.
  const Outcome o = run(s, {partition(1500, 400, {2})});
  check_map(o, clean, 1.05);
  INFO("steps alone " << o.steps_alone_by_agent[2]);
  CHECK(o.steps_alone_by_agent[2] >= 1);
  CHECK(o.joins_by_agent[2] == 1);
  {
    sim::InProcessSwarm swarm(s);
    swarm.add_fault(partition(1500, 400, {2}));
    swarm.run_until(1600);  // the others went on; the partition lasts to about step 1670
    INFO("agent 2 at step " << swarm.agent_runners()[2]->step());
    CHECK(swarm.agent_runners()[2]->step() <= 1500 + 3);
  }
  for (const auto& m : o.last_members) {
    CHECK(m == std::vector<core::AgentId>{0, 1, 2, 3, 4, 5, 6});
  }
  for (std::size_t a = 0; a < o.steps_alone_by_agent.size(); ++a) {
    if (a != 2) CHECK(o.steps_alone_by_agent[a] == 0);
  }
}

TEST_CASE("a revoked role changes hands at the agreed step; the leader and the agents agree",
          "[sim][faults]") {
  const scenario::Scenario s = paper();
  const Outcome clean = run(s, {});
  sim::InProcessSwarm probe(s);
  probe.run_until(2000);
  const core::AgentId informed = probe.leader().informed().front();
  // At the leader's step 2000 it revokes the role: the handover takes effect at 2004 (the
  // first step whose command had not gone out, 2001, plus K = 3). The agent follows the
  // leader up to step 2003; the uninformed agent closest to the target from 2004.
  const sim::Fault revoke = fault(sim::Fault::Kind::revoke, informed, 2000);
  const Outcome o = run(s, {revoke});
  check_map(o, clean, 1.05);
  CHECK(o.revocations == 1);
  CHECK(o.replacements == 0);
  CHECK(o.changed.empty());
  // The rule's promise: no (agent, step) at which the leader and the agent disagree, and no
  // handover learned too late, as long as no agent suspects every holder for K - 1 steps.
  CHECK(o.role_disagreements == 0);
  CHECK(o.late_roles == 0);
  CHECK_FALSE(o.informed_at_end[static_cast<std::size_t>(informed)]);
  CHECK(std::count(o.informed_at_end.begin(), o.informed_at_end.end(), true) == 2);
  INFO("tracking error mean " << o.summary.tracking_error_mean << " vs "
                              << clean.summary.tracking_error_mean);
  CHECK(o.summary.tracking_error_mean < 1.5 * clean.summary.tracking_error_mean);
  const Outcome again = run(s, {revoke});
  CHECK(same_bits(o.estimate, again.estimate));
  CHECK_FALSE(same_bits(o.estimate, clean.estimate));

  // A leader as far behind as it can be (after the selection at step 0, it starts step t only
  // once every agent is at t + 1: the informed ones then wait for its command of t + 1), as
  // one paced by its monitor
  // over DDS, and the runners polled in a shuffled order: the agent taking the role can reach
  // step 2004 before the leader has sent the command of 2004, and waits for it (it knows from
  // the poses); one that only looked for a command would go on uninformed, a step late.
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    scenario::Scenario shorter = s;
    shorter.steps = 2100;
    RoleAgreement roles;
    sim::InProcessSwarm swarm(shorter, {&roles});
    swarm.shuffle_poll_order(seed);
    swarm.leader().set_gate([&swarm](core::Step t) {
      const auto& runners = swarm.agent_runners();
      return t == 0 || std::all_of(runners.begin(), runners.end(),
                                   [t](const auto& r) { return r->finished() || r->step() > t; });
    });
    swarm.add_fault(revoke);
    swarm.run();
    std::uint64_t late_roles = 0;
    for (const auto& r : swarm.agent_runners()) late_roles += r->handovers().late();
    INFO("seed " << seed);
    CHECK(swarm.leader().revocations() == 1);
    CHECK(roles.disagreements == 0);
    CHECK(late_roles == 0);
  }

  // An informed agent about to leave (its role revoked at 2000, stopped for good at 2010):
  // the role had changed hands before it went, so its loss replaces no one.
  const Outcome leaving = run(s, {revoke, fault(sim::Fault::Kind::crash, informed, 2010)});
  check_map(leaving, clean, 1.05);
  CHECK(leaving.revocations == 1);
  CHECK(leaving.replacements == 0);
  CHECK(leaving.role_disagreements == 0);
  CHECK(leaving.changed == std::set<core::AgentId>{informed});
}
