// The agreed-membership rule by itself (protocol::Membership): changes take effect at their
// step, in a fixed order, wherever they are learned from; lateness is counted, not hidden.
#include <catch2/catch.hpp>

#include <vector>

#include "flockmap/protocol/membership.hpp"

using flockmap::protocol::Membership;
using flockmap::protocol::ViewChange;
using Ids = std::vector<flockmap::core::AgentId>;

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
