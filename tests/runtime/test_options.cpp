// The waits a process derives from the swarm's size when the command line does not give them:
// the peer timeout and the start-up's grow as (N/50)^2 above 50 agents (discovery on one
// computer is N^2), and flockmap run passes them on to its children only when given, so each
// process derives the same ones from the scenario.
#include <catch2/catch.hpp>

#include <algorithm>
#include <string>
#include <vector>

#include "flockmap/runtime/options.hpp"

using flockmap::runtime::DdsCliOptions;
namespace rt = flockmap::runtime;

namespace {
bool has(const std::vector<std::string>& args, const std::string& a) {
  return std::find(args.begin(), args.end(), a) != args.end();
}
}  // namespace

TEST_CASE("the timeouts' defaults: unchanged up to 50 agents, (N/50)^2 above") {
  const DdsCliOptions none;
  for (int n : {1, 7, 20, 50}) {
    CHECK(rt::peer_timeout_of(none, n) == 30.0);
    CHECK(rt::startup_timeout_of(none, n) == 60.0);
  }
  CHECK(rt::peer_timeout_of(none, 100) == 120.0);
  CHECK(rt::startup_timeout_of(none, 100) == 240.0);
  CHECK(rt::peer_timeout_of(none, 200) == 480.0);
  CHECK(rt::peer_timeout_of(none, 75) > 30.0);
  CHECK(rt::peer_timeout_of(none, 75) < 120.0);
}

TEST_CASE("given timeouts win over the defaults, and only given ones are passed on") {
  DdsCliOptions o;
  std::vector<std::string> args = rt::dds_arguments(o);
  CHECK_FALSE(has(args, "--timeout"));
  CHECK_FALSE(has(args, "--startup-timeout"));
  o.peer_timeout = 7.5;
  o.startup_timeout = 12.0;
  CHECK(rt::peer_timeout_of(o, 100) == 7.5);
  CHECK(rt::startup_timeout_of(o, 100) == 12.0);
  args = rt::dds_arguments(o);
  REQUIRE(has(args, "--timeout"));
  REQUIRE(has(args, "--startup-timeout"));
  const auto at = std::find(args.begin(), args.end(), "--timeout");
  CHECK(std::stod(*(at + 1)) == 7.5);
}

TEST_CASE("the lease's default: 4 s, N/5 above 20 agents, 10 (N/50)^2 above 50") {
  CHECK(rt::default_lease_seconds(7) == 4.0);
  CHECK(rt::default_lease_seconds(20) == 4.0);
  CHECK(rt::default_lease_seconds(30) == 6.0);
  CHECK(rt::default_lease_seconds(50) == 10.0);
  CHECK(rt::default_lease_seconds(100) == 40.0);
  CHECK(rt::default_lease_seconds(200) == 160.0);
}
