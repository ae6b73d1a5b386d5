// Whether an agent's process still runs (PeerTracker::running), from its writers' liveliness
// as DDS reports it: the rule by which a waiting agent drops a hung neighbour and not the
// healthy one that waits on it (endpoint_loop.hpp).
#include <chrono>

#include <catch2/catch.hpp>

#include "flockmap/dds/peers.hpp"

using flockmap::dds::PeerTracker;
using Running = PeerTracker::Running;
using std::chrono::milliseconds;

TEST_CASE("an agent runs while one of its writers is alive, and stops once all were lost a while") {
  PeerTracker peers(0, 7, 100);
  const auto t0 = std::chrono::steady_clock::now();
  CHECK(peers.running(5, t0) == Running::unknown);  // never matched
  peers.liveliness_changed(5, "w1", +1, 0, t0);  // asserted for the first time
  CHECK(peers.running(5, t0) == Running::yes);
  peers.liveliness_changed(5, "w1", -1, +1, t0 + milliseconds(100));  // lost
  // Lost only a moment ago: a starved reader's timer may have beaten the assertion waiting
  // in its socket.
  CHECK(peers.running(5, t0 + milliseconds(200)) == Running::unknown);
  CHECK(peers.running(5, t0 + milliseconds(100) + PeerTracker::kStoppedAfter) ==
        Running::stopped);
  peers.liveliness_changed(5, "w1", +1, -1, t0 + milliseconds(2000));  // asserted again
  CHECK(peers.running(5, t0 + milliseconds(9000)) == Running::yes);
  CHECK(peers.running(4, t0 + milliseconds(9000)) == Running::unknown);  // others unaffected
}

TEST_CASE("an agent with a writer alive runs, though another of its writers was lost") {
  PeerTracker peers(0, 7, 100);
  const auto t0 = std::chrono::steady_clock::now();
  peers.liveliness_changed(3, "old", +1, 0, t0);
  peers.liveliness_changed(3, "new", +1, 0, t0);
  peers.liveliness_changed(3, "old", -1, +1, t0);
  CHECK(peers.running(3, t0 + milliseconds(5000)) == Running::yes);
  peers.liveliness_changed(3, "new", -1, +1, t0 + milliseconds(5000));
  CHECK(peers.running(3, t0 + milliseconds(5500)) == Running::unknown);
  CHECK(peers.running(3, t0 + milliseconds(6000)) == Running::stopped);
}

TEST_CASE("a writer no longer matched says nothing about its agent") {
  PeerTracker peers(0, 7, 100);
  const auto t0 = std::chrono::steady_clock::now();
  peers.liveliness_changed(2, "w", +1, 0, t0);
  peers.liveliness_changed(2, "w", -1, 0, t0);  // unmatched while alive (a tile move)
  CHECK(peers.running(2, t0 + milliseconds(5000)) == Running::unknown);
  peers.liveliness_changed(2, "w", +1, 0, t0);
  peers.liveliness_changed(2, "w", -1, +1, t0);
  peers.liveliness_changed(2, "w", 0, -1, t0);  // unmatched while lost
  CHECK(peers.running(2, t0 + milliseconds(5000)) == Running::unknown);
  peers.liveliness_changed(2, "w", 0, 0, t0);  // two changes that cancelled out
  CHECK(peers.running(2, t0 + milliseconds(5000)) == Running::unknown);
}
