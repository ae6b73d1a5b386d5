// The live view's snapshot (what /snapshot serves and /events streams): liveness from the
// poses, the global map with unknown cells as null, the numbers the page shows; and the
// --http ADDR:PORT parser.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>
#include <vector>

#include "flockmap/monitor/live_snapshot.hpp"
#include "flockmap/monitor/live_view.hpp"
#include "flockmap/scenario/schedule.hpp"

using namespace flockmap;

namespace {

scenario::Scenario paper_with_steps(core::Step steps) {
  scenario::Scenario s = scenario::builtin_paper_scenario();
  s.steps = steps;
  return s;
}

// A monitor over the paper scenario, fed by hand.
struct Monitor {
  explicit Monitor(core::Step steps)
      : s(paper_with_steps(steps)),
        schedule(scenario::make_schedule(s)),
        grid(s.make_grid()),
        node(grid, grid.sample(*s.make_field()), s.agents.comm_range),
        snapshot(node, s, schedule) {}

  // Step t with the agents in `present` at (id, -id), and the fused maps in `estimates`.
  void step(core::Step t, const std::set<core::AgentId>& present,
            const std::vector<protocol::EstimateReport>& estimates = {}) {
    std::vector<protocol::Pose> poses;
    for (core::AgentId a : present) {
      protocol::Pose p;
      p.agent = a;
      p.step = t;
      p.q = core::Vec2(a, -a);
      poses.push_back(p);
    }
    protocol::LeaderState leader;
    leader.step = t;
    leader.q = core::Vec2(1.0, 2.0);
    leader.informed = {4, 5};
    leader.progress = 0.25;
    monitor::StepInput in;
    in.step = t;
    in.poses = &poses;
    in.leader = &leader;
    for (const auto& e : estimates) in.estimates.push_back(&e);
    const monitor::SeriesRow row = node.on_step(in);
    snapshot.update(poses, leader, row);
  }

  scenario::Scenario s;
  protocol::Schedule schedule;
  core::Grid grid;
  monitor::MonitorNode node;
  monitor::LiveSnapshot snapshot;
};

const std::set<core::AgentId> kEveryone = {0, 1, 2, 3, 4, 5, 6};

}  // namespace

TEST_CASE("before the first step every agent is waiting and every cell unknown") {
  Monitor m(10);
  const auto j = m.snapshot.to_json(0.0);
  CHECK(j["step"] == 0);
  CHECK(j["steps"] == 10);
  CHECK(j["finished"] == false);
  CHECK(j["leader"].is_null());
  CHECK(j["rmse"].is_null());  // NaN is no JSON number
  CHECK(j["known"] == 0);
  CHECK(j["cells"] == 23 * 21);
  CHECK(j["grid"]["nx"] == 23);
  CHECK(j["grid"]["ny"] == 21);
  REQUIRE(j["estimate"].size() == 23u * 21u);
  for (const auto& v : j["estimate"]) CHECK(v.is_null());
  REQUIRE(j["agents"].size() == 7u);
  for (const auto& a : j["agents"]) CHECK(a["state"] == "waiting");
  CHECK(j["alive"] == 0);
  // The colour scale is the true field's range.
  const auto& truth = m.node.truth();
  CHECK(j["scale"]["lo"].get<double>() == *std::min_element(truth.begin(), truth.end()));
  CHECK(j["scale"]["hi"].get<double>() == *std::max_element(truth.begin(), truth.end()));
  CHECK(j["path"].size() == m.s.make_path().waypoints().size());
}

TEST_CASE("an agent absent from the poses is lost from that step on") {
  Monitor m(10);
  m.step(0, kEveryone);
  auto j = m.snapshot.to_json(0.1);
  CHECK(j["step"] == 1);  // steps done
  CHECK(j["alive"] == 7);
  CHECK(j["agents"][4]["informed"] == true);
  CHECK(j["agents"][5]["informed"] == true);
  CHECK(j["agents"][0]["informed"] == false);
  CHECK(j["agents"][3]["x"].get<double>() == 3.0);
  CHECK(j["agents"][3]["y"].get<double>() == -3.0);
  CHECK(j["leader"]["x"].get<double>() == 1.0);
  CHECK(j["leader"]["informed"].get<std::vector<int>>() == std::vector<int>{4, 5});

  m.step(1, {0, 1, 3, 4, 5, 6});
  j = m.snapshot.to_json(0.2);
  CHECK(j["agents"][2]["state"] == "lost");
  CHECK(j["agents"][2]["lost_at"] == 1);
  CHECK(j["agents"][2]["x"].get<double>() == 2.0);  // where it was last seen
  CHECK(j["alive"] == 6);
  CHECK(j["lost"] == 1);
  CHECK(j["agents"][1]["lost_at"].is_null());

  // An agent that the swarm admits again is alive again; lost_at says when it was last lost.
  m.step(2, kEveryone);
  j = m.snapshot.to_json(0.3);
  CHECK(j["agents"][2]["state"] == "alive");
  CHECK(j["agents"][2]["lost_at"] == 1);
  CHECK(j["lost"] == 0);
}

TEST_CASE("known cells carry their estimate to five significant digits, the others null") {
  Monitor m(10);
  protocol::EstimateReport e;
  e.agent = 0;
  e.step = 0;
  e.cells = {{10, 1.234567891, 2.0}, {11, -0.000123456, 1.0}};
  m.step(0, kEveryone, {e});
  const auto j = m.snapshot.to_json(0.0);
  CHECK(j["known"] == 2);
  // The largest true value of the paper field is between 1 and 10 (its peak is about 7.2),
  // so values go to 10^-4: 1.234567891 -> 1.2346 and -0.000123456 -> -0.0001.
  const auto& truth = m.node.truth();
  const double largest = *std::max_element(truth.begin(), truth.end());
  REQUIRE(largest >= 1.0);
  REQUIRE(largest < 10.0);
  CHECK(j["estimate"][10].get<double>() == 1.2346);
  CHECK(j["estimate"][11].get<double>() == -0.0001);
  CHECK(j["estimate"][9].is_null());
  CHECK(j["coverage"].get<double>() == Approx(2.0 / 483.0));
  // The RMSE is the monitor's, over the two known cells.
  const double e10 = 1.234567891 - truth[10], e11 = -0.000123456 - truth[11];
  CHECK(j["rmse"].get<double>() == Approx(std::sqrt((e10 * e10 + e11 * e11) / 2.0)));
  // One line of text: an event's data field.
  CHECK(j.dump().find('\n') == std::string::npos);
}

TEST_CASE("the last step finishes the run") {
  Monitor m(3);
  for (core::Step t = 0; t < 3; ++t) {
    CHECK_FALSE(m.snapshot.finished());
    m.step(t, kEveryone);
  }
  CHECK(m.snapshot.finished());
  const auto j = m.snapshot.to_json(1.0);
  CHECK(j["finished"] == true);
  CHECK(j["step"] == 3);
}

TEST_CASE("the history stays short, spans the run and ends at the latest step") {
  Monitor m(5000);
  for (core::Step t = 0; t < 4321; ++t) m.step(t, kEveryone);
  const auto j = m.snapshot.to_json(1.0);
  const auto& steps = j["history"]["step"];
  CHECK(steps.size() <= 401u);
  CHECK(steps.size() >= 100u);
  CHECK(steps.front() == 0);
  CHECK(steps.back() == 4320);
  for (std::size_t i = 1; i < steps.size(); ++i)
    CHECK(steps[i].get<long>() > steps[i - 1].get<long>());
  CHECK(j["history"]["rmse"].size() == steps.size());
  CHECK(j["history"]["coverage"].size() == steps.size());
}

TEST_CASE("--http takes ADDR:PORT") {
  using monitor::parse_http_endpoint;
  const auto a = parse_http_endpoint("127.0.0.1:8080");
  CHECK(a.host == "127.0.0.1");
  CHECK(a.port == 8080);
  const auto b = parse_http_endpoint("[::1]:65535");
  CHECK(b.host == "::1");
  CHECK(b.port == 65535);
  CHECK(parse_http_endpoint("localhost:1").host == "localhost");
  for (const char* bad : {"", "8080", ":8080", "127.0.0.1:", "127.0.0.1:0", "127.0.0.1:65536",
                          "127.0.0.1:80a", "127.0.0.1:-1", "::1:80", "[::1]8080", "[::1:80",
                          "a b:80", "host/x:80", "127.0.0.1:0000080000"}) {
    INFO(bad);
    CHECK_THROWS_AS(parse_http_endpoint(bad), std::invalid_argument);
  }
}
