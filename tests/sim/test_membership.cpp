// Runners whose views of who is lost differ, as they do over DDS (one process's lease of a
// peer runs out before another's): nobody may wait for ever on a peer that another one dropped.
#include <catch2/catch.hpp>

#include <algorithm>
#include <memory>
#include <vector>

#include "flockmap/agent/factory.hpp"
#include "flockmap/scenario/schedule.hpp"
#include "flockmap/sim/swarm.hpp"

using namespace flockmap;

namespace {

// Another endpoint's view of the swarm: `inner`, except that its failure detector suspects
// `hidden` (as one process's lease of a peer runs out before another's).
class DroppedPeerView final : public protocol::Bus {
 public:
  DroppedPeerView(protocol::Bus& inner, core::AgentId hidden) : inner_(inner), hidden_(hidden) {}
  void publish(const protocol::Pose& m) override { inner_.publish(m); }
  void publish(const protocol::Iterate& m) override { inner_.publish(m); }
  void publish(const protocol::LeaderCommand& m) override { inner_.publish(m); }
  void publish(const protocol::RoleAnnouncement& m) override { inner_.publish(m); }
  void publish(const protocol::LeaderState& m) override { inner_.publish(m); }
  void publish(const protocol::MeasurementReport& m) override { inner_.publish(m); }
  void publish(const protocol::EstimateReport& m) override { inner_.publish(m); }
  const protocol::Pose* pose(core::AgentId a, core::Step s) override { return inner_.pose(a, s); }
  const protocol::Pose* latest_pose(core::AgentId a) override { return inner_.latest_pose(a); }
  const protocol::Pose* pose_at_or_before(core::AgentId a, core::Step s) override {
    return inner_.pose_at_or_before(a, s);
  }
  const protocol::RoleAnnouncement* join_request(core::AgentId a) override {
    return inner_.join_request(a);
  }
  const protocol::Iterate* iterate(core::AgentId a, core::Step s, int r) override {
    return inner_.iterate(a, s, r);
  }
  const protocol::LeaderCommand* leader_command(core::Step s) override {
    return inner_.leader_command(s);
  }
  bool role(core::AgentId a, core::Step s) override { return inner_.role(a, s); }
  const protocol::LeaderState* leader_state(core::Step s) override {
    return inner_.leader_state(s);
  }
  const protocol::MeasurementReport* measurement(core::AgentId a, core::Step s) override {
    return inner_.measurement(a, s);
  }
  const protocol::EstimateReport* estimate(core::AgentId a, core::Step s) override {
    return inner_.estimate(a, s);
  }
  bool suspected(core::AgentId a) override { return a == hidden_ || inner_.suspected(a); }
  void release_before(core::Step s) override { inner_.release_before(s); }

 private:
  protocol::Bus& inner_;
  core::AgentId hidden_;
};

}  // namespace

TEST_CASE("an agent that dropped an informed peer the leader kept still passes the role barrier",
          "[sim][membership]") {
  scenario::Scenario s = scenario::builtin_paper_scenario();
  s.steps = 3;
  // Who the leader informs at step 0 (deterministic): the reference run tells.
  std::vector<core::AgentId> informed;
  {
    sim::InProcessSwarm reference(s);
    reference.run();
    informed = reference.leader().informed();
  }
  REQUIRE(informed.size() == 2);
  const core::AgentId dropped = informed.front();
  // The observer: an uninformed agent, which thinks `dropped` is lost.
  core::AgentId observer = 0;
  while (std::find(informed.begin(), informed.end(), observer) != informed.end()) ++observer;

  const core::Grid grid = s.make_grid();
  const auto truth = std::make_shared<const std::vector<double>>(grid.sample(*s.make_field()));
  const protocol::Schedule schedule = scenario::make_schedule(s);
  std::vector<core::AgentId> ids;
  for (core::AgentId a = 0; a < s.agents.count; ++a) ids.push_back(a);
  sim::InMemoryHub hub(s.agents.count);
  DroppedPeerView view(hub.agent(observer), dropped);
  const auto starts = s.start_positions();
  std::vector<std::unique_ptr<agent::AgentNode>> nodes;
  std::vector<std::unique_ptr<agent::AgentRunner>> runners;
  for (core::AgentId a : ids) {
    nodes.push_back(
        agent::make_simulated_agent(s, a, starts[static_cast<std::size_t>(a)], grid, truth));
    protocol::Bus& bus = a == observer ? static_cast<protocol::Bus&>(view) : hub.agent(a);
    runners.push_back(std::make_unique<agent::AgentRunner>(*nodes.back(), bus, schedule));
  }
  leader::LeaderRunner leader(hub.observer(), s.make_path(), schedule, s.dt);

  for (int pass = 0; pass < 1000 && !runners[static_cast<std::size_t>(observer)]->finished();
       ++pass) {
    leader.poll();
    for (auto& r : runners) r->poll();
  }
  CHECK(runners[static_cast<std::size_t>(observer)]->finished());
  // The others saw nothing lost and ran the whole scenario too.
  for (auto& r : runners) CHECK(r->finished());
  CHECK(leader.finished());
}
