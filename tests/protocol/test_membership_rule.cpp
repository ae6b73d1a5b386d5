// The agreed-membership rule by itself (protocol::Membership): changes take effect at their
// step, in a fixed order, wherever they are learned from; lateness is counted, not hidden.
#include <catch2/catch.hpp>

#include <map>
#include <vector>

#include "flockmap/protocol/bus.hpp"
#include "flockmap/protocol/membership.hpp"

using flockmap::protocol::Membership;
using flockmap::protocol::ViewChange;
using Ids = std::vector<flockmap::core::AgentId>;

namespace {
using namespace flockmap;
// A bus that holds only each agent's latest pose (what learn_ahead reads).
class LatestPoses final : public protocol::Bus {
 public:
  std::map<core::AgentId, protocol::Pose> latest;
  void publish(const protocol::Pose&) override {}
  void publish(const protocol::Iterate&) override {}
  void publish(const protocol::LeaderCommand&) override {}
  void publish(const protocol::RoleAnnouncement&) override {}
  void publish(const protocol::LeaderState&) override {}
  void publish(const protocol::MeasurementReport&) override {}
  void publish(const protocol::EstimateReport&) override {}
  const protocol::Pose* pose(core::AgentId, core::Step) override { return nullptr; }
  const protocol::Pose* latest_pose(core::AgentId a) override {
    const auto it = latest.find(a);
    return it == latest.end() ? nullptr : &it->second;
  }
  const protocol::Iterate* iterate(core::AgentId, core::Step, int) override { return nullptr; }
  const protocol::LeaderCommand* leader_command(core::Step) override { return nullptr; }
  bool role(core::AgentId, core::Step) override { return false; }
  const protocol::LeaderState* leader_state(core::Step) override { return nullptr; }
  const protocol::RoleAnnouncement* join_request(core::AgentId) override { return nullptr; }
  const protocol::MeasurementReport* measurement(core::AgentId, core::Step) override {
    return nullptr;
  }
  const protocol::EstimateReport* estimate(core::AgentId, core::Step) override { return nullptr; }
  bool suspected(core::AgentId) override { return false; }
  void release_before(core::Step) override {}
};
}  // namespace

TEST_CASE("a change takes effect at its step and not before", "[protocol][membership]") {
  Membership m(8, 3, {0, 1, 2, 3});
  CHECK(m.members(0) == Ids{0, 1, 2, 3});
  const ViewChange c = m.propose_leave(2, 10);
  CHECK(c.effective == 13);
  CHECK(m.leaving(2, 10));
  CHECK(m.members(12) == Ids{0, 1, 2, 3});
  CHECK(m.members(13) == Ids{0, 1, 3});
  CHECK_FALSE(m.leaving(2, 13));  // gone, no longer "leaving"
  CHECK(m.left_at(2) == 13);
  CHECK(m.late() == 0);
}

TEST_CASE("a member whose leave is pending is leaving, even when its return is known too",
          "[protocol][membership]") {
  // An agent that finds itself dropped asks at once to join again, so a slow endpoint can
  // learn both changes while still before the leave: it must not wait for the agent then.
  Membership m(8, 3, {0, 1, 2, 3});
  m.learn({{2, false, 13}, {2, true, 18}}, 11);
  CHECK(m.leaving(2, 11));
  CHECK(m.leaving(2, 12));
  CHECK_FALSE(m.leaving(2, 13));  // out, and coming back
  CHECK(m.members(13) == Ids{0, 1, 3});
  CHECK(m.members(18) == Ids{0, 1, 2, 3});
  // No second leave is proposed for it while the first is pending.
  CHECK(m.propose_leave(2, 11).effective < 0);
}

TEST_CASE("two endpoints that learn the same changes in any order agree on every step",
          "[protocol][membership]") {
  const std::vector<ViewChange> changes = {{2, false, 13}, {5, true, 13}, {2, true, 20}, {1, false, 20}};
  Membership a(8, 3, {0, 1, 2, 3});
  Membership b(8, 3, {0, 1, 2, 3});
  a.learn(changes, 10);
  b.learn({changes.rbegin(), changes.rend()}, 11);
  // (views are asked for in step order: earlier ones are folded away)
  for (flockmap::core::Step s = 0; s < 30; ++s) {
    CHECK(a.members(s) == b.members(s));
    CHECK(a.bits(s) == b.bits(s));
    if (s == 13) CHECK(a.members(s) == Ids{0, 1, 3, 5});
    if (s == 20) CHECK(a.members(s) == Ids{0, 2, 3, 5});  // by agent: 1 leaves, 2 joins
  }
  CHECK(Membership::from_bits(a.bits(29), 8) == a.members(29));
  CHECK(a.check(b.bits(25), 25));
  CHECK(a.conflicts() == 0);
  CHECK_FALSE(a.check(Membership(8, 3, {0}).bits(25), 25));
  CHECK(a.conflicts() == 1);
}

TEST_CASE("a change learned after its step is counted late and applied next step",
          "[protocol][membership]") {
  Membership m(8, 3, {0, 1, 2, 3});
  CHECK(m.members(15) == Ids{0, 1, 2, 3});
  CHECK(m.learn({{1, false, 14}}, 15) == 1);
  CHECK(m.late() == 1);
  CHECK(m.members(15) == Ids{0, 1, 2, 3});  // too late for 15 here
  CHECK(m.members(16) == Ids{0, 2, 3});
  CHECK(m.learn({{1, false, 14}}, 16) == 0);  // the same change again is not counted twice
  CHECK(m.late() == 1);
}

TEST_CASE("only changes still to come travel, and an unannounced proposal can be withdrawn",
          "[protocol][membership]") {
  Membership m(8, 3, {0, 1, 2, 3});
  m.propose_leave(3, 4);
  CHECK(m.unannounced().size() == 1);
  CHECK(m.withdraw_leave(3));
  CHECK(m.pending(4).empty());
  CHECK_FALSE(m.leaving(3, 4));
  m.propose_leave(3, 4);
  CHECK(m.announce(4) == std::vector<ViewChange>{{3, false, 7}});
  CHECK_FALSE(m.withdraw_leave(3));  // announced: others may know it
  CHECK(m.pending(6).size() == 1);
  CHECK(m.pending(7).empty());
  // A join proposed for an agent that left is put after any leave still to be proposed.
  const ViewChange j = m.propose_join(3, 7);
  CHECK(j.effective >= 7 + 3);
  CHECK(m.members(j.effective) == Ids{0, 1, 2, 3});
}

TEST_CASE("bad arguments are refused", "[protocol][membership]") {
  CHECK_THROWS_AS(Membership(4, 1, {0}), std::invalid_argument);
  CHECK_THROWS_AS(Membership(4, 3, {0, 4}), std::invalid_argument);
  Membership m(4, 3, {0});
  CHECK(m.learn({{9, false, 5}, {-1, true, 5}}, 0) == 0);  // ids beyond the capacity ignored
  CHECK(m.history().empty());
}

TEST_CASE("an observer reading ahead adopts only what the agents adopt", "[protocol][membership]") {
  // The monitor reads the tracks ahead for leaves it waits on. The agents ignore the pose of a
  // member that is leaving or out, and with it its proposals; so must the monitor. (Before,
  // it adopted them and dropped agents that the swarm kept.)
  Membership m(8, 3, {0, 1, 2, 3});
  m.learn({ViewChange{2, false, 10}}, 5);  // 2 leaves at 10
  CHECK(m.member_at(2, 9));
  CHECK_FALSE(m.member_at(2, 10));
  CHECK(m.members(5) == Ids{0, 1, 2, 3});  // member_at did not fold the view forward
  LatestPoses bus;
  protocol::Pose out;  // 2, out of the view at its pose's step, proposes that 3 leave
  out.agent = 2;
  out.step = 12;
  out.changes = {ViewChange{3, false, 14}};
  bus.latest[2] = out;
  protocol::Pose leaving;  // 1, on its way out at its step, proposes that 0 leave
  leaving.agent = 1;
  leaving.step = 7;
  leaving.changes = {ViewChange{1, false, 9}, ViewChange{0, false, 10}};
  m.learn({ViewChange{1, false, 9}}, 5);
  bus.latest[1] = leaving;
  protocol::Pose member;  // 0, a member, proposes that 3 leave at 11
  member.agent = 0;
  member.step = 8;
  member.changes = {ViewChange{3, false, 11}};
  bus.latest[0] = member;
  CHECK(protocol::learn_ahead(m, bus, 5));
  CHECK(m.members(11) == Ids{0});  // 0's proposal adopted: at 11, 1, 2 and 3 are gone
  CHECK(m.history().count(ViewChange{3, false, 14}) == 0);
  CHECK(m.history().count(ViewChange{0, false, 10}) == 0);
}
