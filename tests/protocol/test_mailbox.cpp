// The mailbox: a second sample for a key it holds is refused, the first one kept; the same
// sample again is a repeat, a different one a conflict, and both are counted apart.
#include <catch2/catch.hpp>

#include "flockmap/protocol/mailbox.hpp"

using namespace flockmap;
using Put = protocol::Mailbox::Put;

TEST_CASE("a repeat is told from a conflicting sample for the same key", "[protocol][mailbox]") {
  protocol::Mailbox box;
  protocol::Pose p;
  p.agent = 3;
  p.step = 12;
  p.q = {1.0, 2.0};
  CHECK(box.put(p) == Put::added);
  CHECK(box.put(p) == Put::repeated);  // the same again: a writer's history delivered anew
  protocol::Pose forged = p;
  forged.q = {50.0, 50.0};  // the same key, elsewhere: a forgery or a second sender
  CHECK(box.put(forged) == Put::conflict);
  REQUIRE(box.pose(3, 12) != nullptr);
  CHECK(box.pose(3, 12)->q == p.q);  // the first one stays
  CHECK(box.latest_pose(3)->q == p.q);
  CHECK(box.duplicates() == 1);
  CHECK(box.conflicts() == 1);

  protocol::EstimateReport e;
  e.agent = 1;
  e.step = 20;
  e.cells = {{7, 0.25, 3.0}};
  CHECK(box.put(e) == Put::added);
  protocol::EstimateReport louder = e;
  louder.cells[0].confidence = 1e300;
  CHECK(box.put(louder) == Put::conflict);
  CHECK(box.estimate(1, 20)->cells[0].confidence == 3.0);
  CHECK(box.conflicts() == 2);
}
