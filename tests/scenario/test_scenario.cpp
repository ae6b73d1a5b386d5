#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "flockmap/core/graph.hpp"
#include "flockmap/core/random.hpp"
#include "flockmap/scenario/scenario.hpp"

namespace {

using Catch::Matchers::Contains;
using flockmap::core::Vec2;
using flockmap::scenario::builtin_paper_yaml;
using flockmap::scenario::parse_scenario;
using flockmap::scenario::Scenario;
using flockmap::scenario::ScenarioError;

/// The built-in paper.yaml with the first line whose text (after indentation) starts with
/// `starts_with` replaced by `replacement` at the same indentation, or removed if
/// `replacement` is empty. Fails the test if there is no such line.
std::string edit_line(const std::string& starts_with, const std::string& replacement,
                      std::string text = builtin_paper_yaml()) {
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    const std::size_t first = text.find_first_not_of(' ', pos);
    if (first < end && text.compare(first, starts_with.size(), starts_with) == 0) {
      const std::string indent = text.substr(pos, first - pos);
      const std::size_t stop = end < text.size() ? end + 1 : end;
      text.replace(pos, stop - pos, replacement.empty() ? "" : indent + replacement + "\n");
      return text;
    }
    pos = end + 1;
  }
  FAIL("no line starts with '" << starts_with << "'");
  return text;
}

/// The built-in paper.yaml with the four Gaussians replaced by the line `replacement` (at the
/// indentation of "gaussians:"), or removed if `replacement` is empty.
std::string without_gaussians(const std::string& replacement) {
  std::string text = builtin_paper_yaml();
  for (const char* g : {"- {theta: 20", "- {theta: 50", "- {theta: 35", "- {theta: 40"}) {
    text = edit_line(g, "", text);
  }
  return edit_line("gaussians:", replacement, text);
}

/// Parses `yaml` and checks that it fails with exactly `key` and a reason containing `reason`.
void check_error(const std::string& yaml, const std::string& key, const std::string& reason) {
  try {
    parse_scenario(yaml, "test.yaml");
  } catch (const ScenarioError& e) {
    CHECK(e.source() == "test.yaml");
    CHECK(e.key() == key);
    CHECK_THAT(e.reason(), Contains(reason));
    CHECK(std::string(e.what()) ==
          (key.empty() ? "test.yaml: " + e.reason() : "test.yaml: " + key + ": " + e.reason()));
    return;
  }
  FAIL("no ScenarioError; expected " << key << ": " << reason);
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

/// Every field of two scenarios, doubles compared bit for bit.
void check_same(const Scenario& a, const Scenario& b) {
  CHECK(a.name == b.name);
  CHECK(a.description == b.description);
  CHECK(a.seed == b.seed);
  REQUIRE(a.field.gaussians.size() == b.field.gaussians.size());
  for (std::size_t j = 0; j < a.field.gaussians.size(); ++j) {
    const auto& ga = a.field.gaussians[j];
    const auto& gb = b.field.gaussians[j];
    CHECK(same_bits(ga.theta, gb.theta));
    for (int i = 0; i < 2; ++i) CHECK(same_bits(ga.mean(i), gb.mean(i)));
    for (int i = 0; i < 4; ++i) CHECK(same_bits(ga.cov(i), gb.cov(i)));
  }
  CHECK(a.field.file == b.field.file);
  CHECK(same_bits(a.grid.x_min, b.grid.x_min));
  CHECK(same_bits(a.grid.x_max, b.grid.x_max));
  CHECK(same_bits(a.grid.y_min, b.grid.y_min));
  CHECK(same_bits(a.grid.y_max, b.grid.y_max));
  CHECK(same_bits(a.grid.spacing, b.grid.spacing));
  CHECK(a.agents.count == b.agents.count);
  REQUIRE(a.agents.positions.size() == b.agents.positions.size());
  for (std::size_t i = 0; i < a.agents.positions.size(); ++i) {
    CHECK(same_bits(a.agents.positions[i].x(), b.agents.positions[i].x()));
    CHECK(same_bits(a.agents.positions[i].y(), b.agents.positions[i].y()));
  }
  CHECK(same_bits(a.agents.start_x_min, b.agents.start_x_min));
  CHECK(same_bits(a.agents.start_x_max, b.agents.start_x_max));
  CHECK(same_bits(a.agents.start_y_min, b.agents.start_y_min));
  CHECK(same_bits(a.agents.start_y_max, b.agents.start_y_max));
  REQUIRE(a.agents.sensing_range.size() == b.agents.sensing_range.size());
  for (std::size_t i = 0; i < a.agents.sensing_range.size(); ++i) {
    CHECK(same_bits(a.agents.sensing_range[i], b.agents.sensing_range[i]));
  }
  CHECK(same_bits(a.agents.comm_range, b.agents.comm_range));
  CHECK(a.agents.informed == b.agents.informed);
  CHECK(a.agents.sense_every == b.agents.sense_every);
  CHECK(a.agents.estimate_every == b.agents.estimate_every);
  CHECK(same_bits(a.agents.max_speed, b.agents.max_speed));
  CHECK(a.consensus.design == b.consensus.design);
  CHECK(same_bits(a.consensus.c_v, b.consensus.c_v));
  CHECK(same_bits(a.consensus.f_w1, b.consensus.f_w1));
  CHECK(same_bits(a.consensus.f_w2, b.consensus.f_w2));
  CHECK(a.consensus_iterations == b.consensus_iterations);
  CHECK(a.temporal == b.temporal);
  const auto& fa = a.flocking;
  const auto& fb = b.flocking;
  for (const auto member :
       {&flockmap::core::FlockingParams::epsilon, &flockmap::core::FlockingParams::h,
        &flockmap::core::FlockingParams::phi_a, &flockmap::core::FlockingParams::phi_b,
        &flockmap::core::FlockingParams::r, &flockmap::core::FlockingParams::d,
        &flockmap::core::FlockingParams::c1_alpha, &flockmap::core::FlockingParams::c2_alpha,
        &flockmap::core::FlockingParams::c1_t, &flockmap::core::FlockingParams::c2_t,
        &flockmap::core::FlockingParams::k1, &flockmap::core::FlockingParams::k2,
        &flockmap::core::FlockingParams::k3, &flockmap::core::FlockingParams::k4,
        &flockmap::core::FlockingParams::k_dam}) {
    CHECK(same_bits(fa.*member, fb.*member));
  }
  CHECK(same_bits(a.k_c, b.k_c));
  CHECK(same_bits(a.leader.speed, b.leader.speed));
  CHECK(a.leader.hold_steps == b.leader.hold_steps);
  CHECK(same_bits(a.dt, b.dt));
  CHECK(a.steps == b.steps);
}

bool connected(const std::vector<Vec2>& positions, double r) {
  return flockmap::core::connected_components(flockmap::core::neighbour_sets(positions, r)) == 1;
}

}  // namespace

TEST_CASE("the built-in paper scenario has the paper's values", "[scenario]") {
  const Scenario s = flockmap::scenario::builtin_paper_scenario();
  CHECK(s.source == "<built-in paper>");
  CHECK(s.name == "paper");
  CHECK_THAT(s.description, Contains("7 agents, 2 informed"));
  CHECK(s.seed == 1);

  CHECK(s.agents.count == 7);
  CHECK(s.agents.informed == 2);
  CHECK(s.agents.positions.empty());
  CHECK(s.agents.start_x_min == -5.0);
  CHECK(s.agents.start_x_max == -3.0);
  CHECK(s.agents.start_y_min == -7.5);
  CHECK(s.agents.start_y_max == -6.0);
  CHECK(s.agents.sensing_range == std::vector<double>(7, 1.6));
  CHECK(s.min_sensing_range() == 1.6);
  CHECK(s.agents.comm_range == 1.2);
  CHECK(s.agents.sense_every == 10);
  CHECK(s.agents.estimate_every == 10);

  // x = -5.5:0.5:5.5 (23 values) by y = -5:0.5:5 (21 values) = 483 cells.
  const auto grid = s.make_grid();
  CHECK(grid.nx() == 23);
  CHECK(grid.ny() == 21);
  CHECK(grid.size() == 483);

  REQUIRE(s.field.file.empty());
  REQUIRE(s.field.gaussians.size() == 4);
  const double theta[4] = {20, 50, 35, 40};
  const double mean[4][2] = {{2.0, 2.0}, {1.0, 0.5}, {4.3, 3.5}, {3.0, -3.0}};
  for (std::size_t j = 0; j < 4; ++j) {
    const auto& g = s.field.gaussians[j];
    CHECK(g.theta == theta[j]);
    CHECK(g.mean.x() == mean[j][0]);
    CHECK(g.mean.y() == mean[j][1]);
    const double diag = j == 0 ? 2.25 : 1.25;
    const double off = j == 0 ? 0.2999 : 0.1666;
    CHECK(g.cov(0, 0) == diag);
    CHECK(g.cov(1, 1) == diag);
    CHECK(g.cov(0, 1) == off);
    CHECK(g.cov(1, 0) == off);
  }
  const auto field = s.make_field();
  REQUIRE(dynamic_cast<const flockmap::core::GaussianMixtureField*>(field.get()) != nullptr);
  // Only term 2 matters at (1, 0.5) to first order; F there is at least its peak,
  // 50 / (2 pi sqrt(det C2)) = 50 / (2 pi sqrt(1.25^2 - 0.1666^2)) = 6.42...
  CHECK(field->at(Vec2(1.0, 0.5)) > 6.4);

  CHECK(s.consensus.design == flockmap::core::WeightDesign::ratio);
  CHECK(s.consensus.c_v == 0.01);
  CHECK(s.consensus.f_w1 == 0.9);
  CHECK(s.consensus.f_w2 == 0.9);
  CHECK(s.temporal == flockmap::core::TemporalMode::weighted);

  CHECK(s.flocking.epsilon == 0.1);
  CHECK(s.flocking.phi_a == 5.0);
  CHECK(s.flocking.phi_b == 5.0);
  CHECK(s.k_c == 1.2);
  CHECK(s.flocking.r == 1.2);        // = comm_range
  CHECK(s.flocking.d == 1.2 / 1.2);  // = comm_range / k_c
  // The gains flockmap chose are the file's business; what the comments promise is a relation:
  CHECK(s.flocking.c2_alpha == Approx(2.0 * std::sqrt(s.flocking.c1_alpha)).epsilon(1e-12));
  CHECK(s.flocking.c2_t == Approx(2.0 * std::sqrt(s.flocking.c1_t)).epsilon(1e-12));
  CHECK(s.flocking.k1 > 0.9);
  CHECK(s.flocking.k1 < 1.0);

  CHECK_FALSE(s.steps.has_value());
  CHECK(s.total_steps() == s.make_path().end_step(0.02));
  CHECK(s.total_steps() > s.leader.hold_steps);
}

TEST_CASE("the text editing helper changes exactly one line", "[scenario]") {
  const Scenario s = parse_scenario(edit_line("count: 7", "count: 9"), "test.yaml");
  CHECK(s.agents.count == 9);
  CHECK(s.agents.sensing_range.size() == 9);
  const Scenario t = parse_scenario(edit_line("steps: until_path_end", "steps: 1234"), "t");
  REQUIRE(t.steps.has_value());
  CHECK(*t.steps == 1234);
  CHECK(t.total_steps() == 1234);
  const Scenario u = parse_scenario(edit_line("description:", ""), "t");
  CHECK(u.description.empty());  // the one optional key
}

TEST_CASE("missing keys are rejected", "[scenario][errors]") {
  check_error(edit_line("comm_range:", ""), "agents.comm_range", "missing key");
  check_error(edit_line("name:", ""), "name", "missing key");
  check_error(edit_line("k_dam:", ""), "flocking.k_dam", "missing key");
  check_error(edit_line("dt:", ""), "time.dt", "missing key");
  check_error(edit_line("start_region:", ""), "agents.start_region", "missing key");
  check_error(edit_line("temporal:", ""), "temporal", "missing key");
  // A whole section: remove "sensing:" and its only key.
  check_error(edit_line("sensing:", "", edit_line("c_v:", "")), "sensing", "missing key");
}

TEST_CASE("unknown keys are rejected, with a suggestion when one is close", "[scenario][errors]") {
  check_error(edit_line("comm_range:", "comm_rang: 1.2"), "agents.comm_rang",
              "unknown key 'comm_rang' (did you mean 'comm_range'?)");
  check_error(edit_line("seed:", "sede: 1"), "sede", "unknown key 'sede' (did you mean 'seed'?)");
  check_error(edit_line("k_dam:", "kdam: 0.5"), "flocking.kdam", "did you mean 'k_dam'?");
  check_error(edit_line("hold_steps:", "hold_steps: 500\n  wobble: 3"), "leader.wobble",
              "unknown key 'wobble'");
  const std::string reason_without_hint = [] {
    try {
      parse_scenario(edit_line("hold_steps:", "hold_steps: 500\n  wobble: 3"), "t");
    } catch (const ScenarioError& e) {
      return e.reason();
    }
    return std::string();
  }();
  CHECK(reason_without_hint == "unknown key 'wobble'");
  check_error(edit_line("- {theta: 35",
                        "- {theta: 35, mean: [4.3, 3.5], cov: [[1, 0], [0, 1]], "
                        "weight: 2}"),
              "field.gaussians[2].weight", "unknown key 'weight'");
  check_error(edit_line("start_region:", "start_region: {x: [-5.0, -3.0], z: [-7.5, -6.0]}"),
              "agents.start_region.z", "unknown key 'z'");
  check_error(builtin_paper_yaml() + "extra: 1\n", "extra", "unknown key 'extra'");
}

TEST_CASE("duplicate keys and YAML syntax errors are rejected", "[scenario][errors]") {
  check_error(edit_line("comm_range:", "comm_range: 1.2\n  comm_range: 1.3"), "agents.comm_range",
              "duplicate key");
  check_error(edit_line("x: [-5.5, 5.5]", "x: [-5.5, 5.5"), "", "YAML syntax error at line");
  check_error("", "", "expected a map of scenario settings, got nothing");
  check_error("- 1\n- 2\n", "", "expected a map of scenario settings, got a list");
}

TEST_CASE("values of the wrong type are rejected", "[scenario][errors]") {
  check_error(edit_line("comm_range:", "comm_range: abc"), "agents.comm_range",
              "expected a number, got 'abc'");
  check_error(edit_line("comm_range:", "comm_range: \"1.2\""), "agents.comm_range",
              "expected a number, got the string '1.2'");
  check_error(edit_line("comm_range:", "comm_range: [1.2]"), "agents.comm_range",
              "expected a number, got a list");
  check_error(edit_line("comm_range:", "comm_range:"), "agents.comm_range",
              "expected a number, got nothing");
  check_error(edit_line("count: 7", "count: 7.5"), "agents.count",
              "expected an integer, got the non-integer '7.5'");
  check_error(edit_line("count: 7", "count: seven"), "agents.count",
              "expected an integer, got 'seven'");
  check_error(edit_line("seed:", "seed: -1"), "seed", "must not be negative, got -1");
  check_error(edit_line("seed:", "seed: 1.5"), "seed", "non-integer '1.5'");
  check_error(edit_line("hold_steps:", "hold_steps: 1e3"), "leader.hold_steps",
              "expected an integer, got the non-integer '1e3'");
  check_error(edit_line("x: [-5.5, 5.5]", "x: {min: -5.5, max: 5.5}"), "grid.x",
              "expected [min, max], got a map");
  check_error(edit_line("x: [-5.5, 5.5]", "x: [-5.5, 0, 5.5]"), "grid.x",
              "expected [min, max], got a list of 3 values");
  check_error(without_gaussians("gaussians: {theta: 1}"), "field.gaussians",
              "expected a list of Gaussians {theta, mean, cov}, got a map");
  check_error(edit_line("start_region:", "start_region: [1, 2]"), "agents.start_region",
              "expected a map, got a list");
  check_error(edit_line("name:", "name: [a, b]"), "name", "expected a string, got a list");
  check_error(edit_line("steps:", "steps: forever"), "time.steps",
              "expected a number of steps or until_path_end, got 'forever'");
  check_error(edit_line("steps:", "steps: 10.5"), "time.steps", "non-integer '10.5'");
}

TEST_CASE("non-finite numbers are rejected", "[scenario][errors]") {
  check_error(edit_line("dt:", "dt: .nan"), "time.dt", "expected a finite number, got '.nan'");
  check_error(edit_line("speed:", "speed: .inf"), "leader.speed",
              "expected a finite number, got '.inf'");
  check_error(
      edit_line("- {theta: 20", "- {theta: -.Inf, mean: [2.0, 2.0], cov: [[1, 0], [0, 1]]}"),
      "field.gaussians[0].theta", "expected a finite number, got '-.Inf'");
  check_error(edit_line("spacing:", "spacing: 1e999"), "grid.spacing", "finite number");
}

TEST_CASE("weight fractions must lie strictly inside (0, 1)", "[scenario][errors]") {
  check_error(edit_line("f_w1:", "f_w1: 0"), "consensus.f_w1",
              "must be strictly between 0 and 1, got 0");
  check_error(edit_line("f_w1:", "f_w1: 1"), "consensus.f_w1",
              "must be strictly between 0 and 1, got 1");
  check_error(edit_line("f_w1:", "f_w1: 1.5"), "consensus.f_w1",
              "must be strictly between 0 and 1, got 1.5");
  check_error(edit_line("f_w2:", "f_w2: 0.0"), "consensus.f_w2",
              "must be strictly between 0 and 1, got 0.0");
  check_error(edit_line("f_w2:", "f_w2: 1.0"), "consensus.f_w2",
              "must be strictly between 0 and 1, got 1.0");
  check_error(edit_line("f_w2:", "f_w2: -0.2"), "consensus.f_w2",
              "must be strictly between 0 and 1, got -0.2");
  CHECK(parse_scenario(edit_line("f_w1:", "f_w1: 0.999"), "t").consensus.f_w1 == 0.999);
}

TEST_CASE("ranges and gains are checked", "[scenario][errors]") {
  check_error(edit_line("comm_range:", "comm_range: -1.2"), "agents.comm_range",
              "must be positive, got -1.2");
  check_error(edit_line("sensing_range:", "sensing_range: 0"), "agents.sensing_range",
              "must be positive, got 0");
  check_error(edit_line("sensing_range:", "sensing_range: -1.6"), "agents.sensing_range",
              "must be positive, got -1.6");
  check_error(edit_line("sense_every:", "sense_every: 0"), "agents.sense_every",
              "must be at least 1, got 0");
  check_error(edit_line("estimate_every:", "estimate_every: 0"), "agents.estimate_every",
              "must be at least 1, got 0");
  check_error(edit_line("c_v:", "c_v: 1"), "sensing.c_v", "must be strictly between 0 and 1");
  check_error(edit_line("iterations:", "iterations: 0"), "consensus.iterations",
              "must be at least 1, got 0");
  check_error(edit_line("epsilon:", "epsilon: 1"), "flocking.epsilon",
              "must be strictly between 0 and 1");
  check_error(edit_line("h:", "h: 0"), "flocking.h", "must be strictly between 0 and 1");
  check_error(edit_line("a:", "a: 6"), "flocking.a", "a (6) must not exceed b (5.0)");
  check_error(edit_line("b:", "b: 0"), "flocking.b", "must be positive");
  check_error(edit_line("k_c:", "k_c: 0"), "flocking.k_c", "must be positive");
  check_error(edit_line("c1_alpha:", "c1_alpha: -1"), "flocking.c1_alpha",
              "must not be negative, got -1");
  check_error(edit_line("k1:", "k1: 0.9"), "flocking.k1", "must be strictly between 0.9 and 1");
  check_error(edit_line("k1:", "k1: 1"), "flocking.k1", "must be strictly between 0.9 and 1");
  check_error(edit_line("k4:", "k4: 1"), "flocking.k4", "must be strictly between 0 and 1");
  check_error(edit_line("k_dam:", "k_dam: 0"), "flocking.k_dam", "must be positive");
  check_error(edit_line("speed:", "speed: 0"), "leader.speed", "must be positive, got 0");
  check_error(edit_line("hold_steps:", "hold_steps: -1"), "leader.hold_steps",
              "must be at least 0, got -1");
  check_error(edit_line("dt:", "dt: -0.02"), "time.dt", "must be positive, got -0.02");
  check_error(edit_line("steps:", "steps: 0"), "time.steps", "must be at least 1, got 0");
  CHECK(parse_scenario(edit_line("hold_steps:", "hold_steps: 0"), "t").leader.hold_steps == 0);
  CHECK(parse_scenario(edit_line("c1_alpha:", "c1_alpha: 0"), "t").flocking.c1_alpha == 0.0);
}

TEST_CASE("agent counts are checked", "[scenario][errors]") {
  check_error(edit_line("count: 7", "count: 0"), "agents.count", "must be at least 1, got 0");
  check_error(edit_line("count: 7", "count: -3"), "agents.count", "must be at least 1, got -3");
  check_error(edit_line("informed:", "informed: 8"), "agents.informed",
              "8 informed agents but only 7 agents");
  check_error(edit_line("informed:", "informed: -1"), "agents.informed",
              "must be at least 0, got -1");
  check_error(edit_line("count: 7", "count: 99999999999"), "agents.count", "must be at most");
  CHECK(parse_scenario(edit_line("informed:", "informed: 7"), "t").agents.informed == 7);
  CHECK(parse_scenario(edit_line("informed:", "informed: 0"), "t").agents.informed == 0);
}

TEST_CASE("agents.max_speed: optional, 4 x leader.speed by default, positive", "[scenario]") {
  CHECK(flockmap::scenario::builtin_paper_scenario().agents.max_speed == 1.8);
  const Scenario fallback = parse_scenario(edit_line("max_speed:", ""), "test.yaml");
  CHECK(fallback.agents.max_speed == 4.0 * fallback.leader.speed);
  const Scenario faster = parse_scenario(
      edit_line("speed: 0.45", "speed: 2", edit_line("max_speed:", "")), "test.yaml");
  CHECK(faster.agents.max_speed == 8.0);
  check_error(edit_line("max_speed:", "max_speed: 0"), "agents.max_speed", "");
  check_error(edit_line("max_speed:", "max_speed: -1"), "agents.max_speed", "");
}

TEST_CASE("agents.capacity: ids for joining agents, never fewer than count", "[scenario]") {
  CHECK(parse_scenario(builtin_paper_yaml(), "t").agents.capacity == 7);
  const std::string roomy = edit_line("count: 7", "count: 7\n  capacity: 10");
  const Scenario s = parse_scenario(roomy, "t");
  CHECK(s.agents.capacity == 10);
  CHECK(parse_scenario(flockmap::scenario::to_yaml(s), "t").agents.capacity == 10);
  check_error(edit_line("count: 7", "count: 7\n  capacity: 5"), "agents.capacity",
              "5 is fewer than agents.count = 7");
  // --agents keeps the spare ids spare.
  Scenario more = s;
  flockmap::scenario::Overrides o;
  o.agents = 20;
  flockmap::scenario::apply_overrides(more, o);
  CHECK(more.agents.capacity == 23);
}

TEST_CASE("enumerations are checked", "[scenario][errors]") {
  check_error(edit_line("weights:", "weights: wd3"), "consensus.weights",
              "expected ratio, wd1 or wd2, got 'wd3'");
  check_error(edit_line("temporal:", "temporal: median"), "temporal",
              "expected weighted or average, got 'median'");
  CHECK(parse_scenario(edit_line("weights:", "weights: wd2"), "t").consensus.design ==
        flockmap::core::WeightDesign::wd2);
  CHECK(parse_scenario(edit_line("temporal:", "temporal: average"), "t").temporal ==
        flockmap::core::TemporalMode::average);
}

TEST_CASE("the grid is checked", "[scenario][errors]") {
  check_error(edit_line("x: [-5.5, 5.5]", "x: [5.5, -5.5]"), "grid.x",
              "max (-5.5) must be greater than min (5.5)");
  check_error(edit_line("y: [-5.0, 5.0]", "y: [1, 1]"), "grid.y", "must be greater than min");
  check_error(edit_line("spacing:", "spacing: 0"), "grid.spacing", "must be positive, got 0");
  // 11 / 0.3 is not a whole number of cells: the Grid constructor's message, on key "grid".
  try {
    parse_scenario(edit_line("spacing:", "spacing: 0.3"), "test.yaml");
    FAIL("no error");
  } catch (const ScenarioError& e) {
    CHECK(e.key() == "grid");
    CHECK_FALSE(e.reason().empty());
  }
}

TEST_CASE("Gaussians are checked", "[scenario][errors]") {
  const std::string third = "- {theta: 35";
  check_error(
      edit_line(third, "- {theta: 35, mean: [4.3, 3.5], cov: [[1.25, 0.2], [0.1666, 1.25]]}"),
      "field.gaussians[2].cov", "covariance must be symmetric, got 0.2 and 0.1666");
  check_error(edit_line(third, "- {theta: 35, mean: [4.3, 3.5], cov: [[1, 2], [2, 1]]}"),
              "field.gaussians[2].cov", "covariance must be positive definite");
  check_error(edit_line(third, "- {theta: 35, mean: [4.3, 3.5], cov: [[-1, 0], [0, -1]]}"),
              "field.gaussians[2].cov", "covariance must be positive definite");
  check_error(edit_line(third, "- {theta: 35, mean: [4.3, 3.5], cov: [1.25, 0, 0, 1.25]}"),
              "field.gaussians[2].cov", "got a list of 4 entries");
  check_error(edit_line(third, "- {theta: 35, mean: [4.3, 3.5], cov: [1.25, 1.25]}"),
              "field.gaussians[2].cov[0]", "expected a row of 2 numbers");
  check_error(edit_line(third, "- {theta: 35, mean: [4.3, 3.5], cov: [[1, 0], [0, 1], [0, 0]]}"),
              "field.gaussians[2].cov", "got a list of 3 entries");
  check_error(edit_line(third, "- {theta: 35, mean: [4.3, 3.5], cov: [[1, 0], [0, x]]}"),
              "field.gaussians[2].cov[1][1]", "expected a number, got 'x'");
  check_error(edit_line(third, "- {theta: 35, mean: [4.3], cov: [[1, 0], [0, 1]]}"),
              "field.gaussians[2].mean", "expected a point [x, y], got a list of 1 values");
  check_error(edit_line(third, "- {theta: 35, cov: [[1, 0], [0, 1]]}"), "field.gaussians[2].mean",
              "missing key");
  check_error(edit_line(third, "- 35"), "field.gaussians[2]", "expected a map, got '35'");
  // An empty list: the four entries removed, "gaussians: []".
  check_error(without_gaussians("gaussians: []"), "field.gaussians",
              "must list at least one Gaussian");
  // Both a list and a file, or neither.
  check_error(edit_line("gaussians:", "file: truth.csv\n  gaussians:"), "field",
              "give either gaussians or file, not both");
  {
    const std::string neither = edit_line("field:", "field: {}", without_gaussians(""));
    check_error(neither, "field.gaussians", "missing key (or give field.file)");
  }
  // Within 1e-12 of symmetric is accepted, and made exactly symmetric.
  const Scenario s =
      parse_scenario(edit_line(third,
                               "- {theta: 35, mean: [4.3, 3.5], cov: [[1.25, 0.1666], "
                               "[0.16660000000000003, 1.25]]}"),
                     "t");
  CHECK(s.field.gaussians[2].cov(0, 1) == s.field.gaussians[2].cov(1, 0));
  CHECK(s.field.gaussians[2].cov(0, 1) == Approx(0.1666).epsilon(1e-15));
}

TEST_CASE("start regions and explicit positions are checked", "[scenario][errors]") {
  const std::string region = "start_region:";
  check_error(edit_line(region, "start_region: {x: [-3.0, -5.0], y: [-7.5, -6.0]}"),
              "agents.start_region.x", "max (-5.0) must be at least min (-3.0)");
  check_error(edit_line(region, "start_region: {x: [-5.0, -3.0]}"), "agents.start_region.y",
              "missing key");
  // A single point is a valid (if degenerate) region.
  CHECK_NOTHROW(parse_scenario(edit_line(region, "start_region: {x: [1, 1], y: [2, 2]}"), "t"));

  const std::string seven = "positions: [[0, 0], [1, 0], [2, 0], [3, 0], [4, 0], [5, 0], [6, 0]]";
  const Scenario s = parse_scenario(edit_line(region, seven), "t");
  REQUIRE(s.agents.positions.size() == 7);
  CHECK(s.agents.positions[6] == Vec2(6, 0));
  CHECK(s.start_positions() == s.agents.positions);

  check_error(edit_line(region, "positions: [[0, 0], [1, 0], [2, 0], [3, 0], [4, 0], [5, 0]]"),
              "agents.positions", "expected 7 positions (one per agent), got 6");
  check_error(edit_line(region, "positions: [[0, 0], [1, 0], [2], [3, 0], [4, 0], [5, 0], [6, 0]]"),
              "agents.positions[2]", "expected a point [x, y], got a list of 1 values");
  check_error(edit_line(region, "positions: {a: 1}"), "agents.positions",
              "expected a list of points [x, y], got a map");
  check_error(edit_line(region, region + " {x: [-5.0, -3.0], y: [-7.5, -6.0]}\n  " + seven),
              "agents", "give either start_region or positions, not both");
}

TEST_CASE("per-agent sensing ranges are checked", "[scenario][errors]") {
  const Scenario s = parse_scenario(
      edit_line("sensing_range:", "sensing_range: [1.6, 1.5, 1.4, 1.3, 1.2, 1.1, 2]"), "t");
  CHECK(s.agents.sensing_range == std::vector<double>{1.6, 1.5, 1.4, 1.3, 1.2, 1.1, 2.0});
  CHECK(s.min_sensing_range() == 1.1);
  check_error(edit_line("sensing_range:", "sensing_range: [1.6, 1.6, 1.6]"), "agents.sensing_range",
              "expected one sensing range per agent (7), got 3");
  check_error(edit_line("sensing_range:", "sensing_range: [1.6, 1.6, 1.6, -1, 1.6, 1.6, 1.6]"),
              "agents.sensing_range[3]", "must be positive, got -1");
  check_error(edit_line("sensing_range:", "sensing_range: {all: 1.6}"), "agents.sensing_range",
              "expected a number or a list of 7 numbers, got a map");
}

TEST_CASE("load_scenario reads files and resolves a relative field file", "[scenario]") {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "flockmap_test_scenario";
  fs::remove_all(dir);
  fs::create_directories(dir / "sub");

  SECTION("a missing file") {
    try {
      flockmap::scenario::load_scenario((dir / "nope.yaml").string());
      FAIL("no error");
    } catch (const ScenarioError& e) {
      CHECK(e.source() == (dir / "nope.yaml").string());
      CHECK(e.key().empty());
      CHECK_THAT(e.reason(), Contains("no such scenario file"));
    }
  }

  SECTION("a file whose errors name it") {
    const fs::path file = dir / "bad.yaml";
    std::ofstream(file) << edit_line("informed:", "informed: 9");
    try {
      flockmap::scenario::load_scenario(file.string());
      FAIL("no error");
    } catch (const ScenarioError& e) {
      CHECK(std::string(e.what()) ==
            file.string() + ": agents.informed: 9 informed agents but only 7 agents");
    }
  }

  SECTION("a lattice field next to the scenario") {
    {
      std::ofstream csv(dir / "sub" / "truth.csv");
      csv << "x,y,value\n";
      for (int iy = 0; iy < 3; ++iy) {
        for (int ix = 0; ix < 3; ++ix) csv << ix << ',' << iy << ',' << ix + 10 * iy << '\n';
      }
    }
    const fs::path file = dir / "sub" / "lattice.yaml";
    std::ofstream(file) << without_gaussians("file: truth.csv");
    const Scenario s = flockmap::scenario::load_scenario(file.string());
    CHECK(s.source == file.string());
    CHECK(s.field.gaussians.empty());
    CHECK(fs::path(s.field.file).is_absolute());
    CHECK(fs::equivalent(s.field.file, dir / "sub" / "truth.csv"));
    const auto field = s.make_field();
    // Bilinear between the lattice values value = x + 10 y.
    CHECK(field->at(Vec2(1.5, 0.5)) == Approx(6.5));

    // A field file that does not exist is reported on load.
    std::ofstream(file) << edit_line("file:", "file: missing.csv", flockmap::scenario::to_yaml(s));
    try {
      flockmap::scenario::load_scenario(file.string());
      FAIL("no error");
    } catch (const ScenarioError& e) {
      CHECK(e.key() == "field.file");
      CHECK_THAT(e.reason(), Contains("missing.csv"));
    }
  }
  fs::remove_all(dir);
}

TEST_CASE("overrides", "[scenario]") {
  using flockmap::scenario::apply_overrides;
  using flockmap::scenario::Overrides;
  const Scenario paper = flockmap::scenario::builtin_paper_scenario();

  SECTION("--agents re-expands a scalar sensing range") {
    Scenario s = paper;
    Overrides o;
    o.agents = 12;
    apply_overrides(s, o);
    CHECK(s.agents.count == 12);
    CHECK(s.agents.sensing_range == std::vector<double>(12, 1.6));
    CHECK(s.start_positions().size() == 12);
    o.agents = 2;
    apply_overrides(s, o);
    CHECK(s.agents.count == 2);
    CHECK(s.agents.sensing_range == std::vector<double>(2, 1.6));
  }

  SECTION("--agents must be at least 1 and at least informed") {
    Scenario s = paper;
    Overrides o;
    o.agents = 0;
    try {
      apply_overrides(s, o);
      FAIL("no error");
    } catch (const ScenarioError& e) {
      CHECK(e.key() == "--agents");
      CHECK_THAT(e.reason(), Contains("must be at least 1"));
    }
    o.agents = 1;
    try {
      apply_overrides(s, o);
      FAIL("no error");
    } catch (const ScenarioError& e) {
      CHECK(e.key() == "--agents");
      CHECK_THAT(e.reason(), Contains("--agents 1") && Contains("agents.informed = 2"));
    }
    CHECK(s.agents.count == 7);  // unchanged by a failed override
  }

  SECTION("--agents conflicts with explicit positions of another count") {
    Scenario s = parse_scenario(
        edit_line("start_region:",
                  "positions: [[0, 0], [1, 0], [2, 0], [3, 0], [4, 0], [5, 0], [6, 0]]"),
        "t");
    Overrides o;
    o.agents = 5;
    try {
      apply_overrides(s, o);
      FAIL("no error");
    } catch (const ScenarioError& e) {
      CHECK(e.key() == "--agents");
      CHECK_THAT(e.reason(), Contains("--agents 5 conflicts with the 7 explicit positions"));
    }
    o.agents = 7;
    CHECK_NOTHROW(apply_overrides(s, o));
  }

  SECTION("--agents conflicts with per-agent sensing ranges of another count") {
    Scenario s = parse_scenario(
        edit_line("sensing_range:", "sensing_range: [1.6, 1.5, 1.4, 1.3, 1.2, 1.1, 2]"), "t");
    Overrides o;
    o.agents = 8;
    try {
      apply_overrides(s, o);
      FAIL("no error");
    } catch (const ScenarioError& e) {
      CHECK(e.key() == "--agents");
      CHECK_THAT(e.reason(), Contains("agents.sensing_range"));
    }
  }

  SECTION("--seed, --weights and --temporal set their fields") {
    Scenario s = paper;
    Overrides o;
    o.seed = 42;
    o.weights = flockmap::core::WeightDesign::wd1;
    o.temporal = flockmap::core::TemporalMode::average;
    apply_overrides(s, o);
    CHECK(s.seed == 42);
    CHECK(s.consensus.design == flockmap::core::WeightDesign::wd1);
    CHECK(s.temporal == flockmap::core::TemporalMode::average);
    CHECK(s.agents.count == 7);
  }
}

TEST_CASE("to_yaml round-trips every field", "[scenario]") {
  using flockmap::scenario::to_yaml;

  SECTION("the built-in scenario") {
    const Scenario s = flockmap::scenario::builtin_paper_scenario();
    const std::string text = to_yaml(s);
    CHECK_THAT(text, Contains("start_region:") && Contains("sensing_range: 1.6") &&
                         Contains("steps: until_path_end"));
    Scenario t = parse_scenario(text, s.source);
    check_same(s, t);
    CHECK(to_yaml(t) == text);
  }

  SECTION("explicit positions, per-agent ranges and awkward numbers") {
    std::string yaml =
        edit_line("start_region:",
                  "positions: [[0.1, 0.2], [1e-300, -0], [0.30000000000000004, 2], [3, 1e22], "
                  "[4.000000000000001, 0], [5, 0], [6, 0]]");
    yaml = edit_line("sensing_range:", "sensing_range: [1.6, 1.5, 1.4, 1.3, 1.2, 1.1, 2]", yaml);
    yaml = edit_line("steps:", "steps: 4321", yaml);
    yaml = edit_line("seed:", "seed: 18446744073709551615", yaml);
    yaml = edit_line("name:", "name: \"odd \\\"name\\\" \\\\ with: colon # and hash\"", yaml);
    yaml = edit_line("description:", "description: \"line one\\nline two\\ttab\"", yaml);
    yaml = edit_line("dt:", "dt: 0.1234567890123456789", yaml);
    const Scenario s = parse_scenario(yaml, "x");
    CHECK(s.seed == UINT64_MAX);
    CHECK(s.name == "odd \"name\" \\ with: colon # and hash");
    CHECK(s.description == "line one\nline two\ttab");
    CHECK(std::signbit(s.agents.positions[1].y()));

    const std::string text = to_yaml(s);
    CHECK_THAT(text,
               Contains("positions:") && Contains("sensing_range: [") && Contains("steps: 4321"));
    CHECK_FALSE(text.find("start_region") != std::string::npos);
    const Scenario t = parse_scenario(text, "x");
    check_same(s, t);
  }

  SECTION("a lattice field file") {
    const std::string yaml = without_gaussians("file: \"/some where/truth.csv\"");
    const Scenario s = parse_scenario(yaml, "x");
    CHECK(s.field.file == "/some where/truth.csv");
    check_same(s, parse_scenario(flockmap::scenario::to_yaml(s), "x"));
  }
}

TEST_CASE("start_positions samples a connected start in the region", "[scenario]") {
  const Scenario s = flockmap::scenario::builtin_paper_scenario();
  const auto p = s.start_positions();
  REQUIRE(p.size() == 7);
  CHECK(p == s.start_positions());  // deterministic for one seed
  for (const auto& q : p) {
    CHECK(q.x() >= -5.0);
    CHECK(q.x() <= -3.0);
    CHECK(q.y() >= -7.5);
    CHECK(q.y() <= -6.0);
  }
  CHECK(connected(p, s.agents.comm_range));

  Scenario other = s;
  other.seed = 2;
  const auto p2 = other.start_positions();
  CHECK(p2 != p);
  CHECK(connected(p2, s.agents.comm_range));

  // Agent 0 takes the first draw of the seed's start stream (x, then y); every later agent
  // is at least d / 2 from all others.
  flockmap::core::Rng rng(
      flockmap::core::derive_seed(s.seed, flockmap::core::kStartPositionStream));
  const double x0 = rng.uniform(-5.0, -3.0);
  const double y0 = rng.uniform(-7.5, -6.0);
  CHECK(p[0] == Vec2(x0, y0));
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = i + 1; j < p.size(); ++j)
      CHECK((p[i] - p[j]).norm() >= 0.5 * s.flocking.d);
  }

  // Many seeds: every start connected and inside the region.
  for (std::uint64_t seed = 3; seed < 50; ++seed) {
    other.seed = seed;
    const auto q = other.start_positions();
    CHECK(connected(q, s.agents.comm_range));
  }
}

TEST_CASE("start_positions gives up on a region too wide to connect", "[scenario]") {
  Scenario s = parse_scenario(
      edit_line("start_region:", "start_region: {x: [0, 1000], y: [0, 1000]}"), "wide.yaml");
  try {
    s.start_positions();
    FAIL("no error");
  } catch (const ScenarioError& e) {
    CHECK(e.source() == "wide.yaml");
    CHECK(e.key() == "agents.start_region");
    CHECK_THAT(e.reason(), Contains("could not place 7 agents"));
  }
}

TEST_CASE("first_difference names the first key at which two scenarios differ", "[scenario]") {
  using flockmap::scenario::first_difference;
  using flockmap::scenario::to_yaml;
  const Scenario a = parse_scenario(builtin_paper_yaml(), "t");
  CHECK(first_difference(to_yaml(a), to_yaml(a)).empty());
  Scenario elsewhere = a;
  elsewhere.source = "/somewhere/else.yaml";  // only the header comment differs
  CHECK(first_difference(to_yaml(a), to_yaml(elsewhere)).empty());
  Scenario b = a;
  b.agents.comm_range = 1.3;
  const std::string d = first_difference(to_yaml(a), to_yaml(b));
  INFO(d);
  CHECK(d.rfind("agents.comm_range: ", 0) == 0);
  CHECK(d.find("1.3") != std::string::npos);
  Scenario c = a;
  c.consensus.f_w1 = 0.25;
  CHECK(first_difference(to_yaml(a), to_yaml(c)).rfind("consensus.f_w1: ", 0) == 0);
}
