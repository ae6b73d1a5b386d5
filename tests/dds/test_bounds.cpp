// What a receiver enforces beyond the IDL's rules (fdd::Limits, from_wire): the values that
// physics and the scenario allow. Every sample a genuine swarm sends passes, with every
// fusion variant, sensing every few steps and unequal sensing ranges (a bound that refused a
// genuine sample would stall the swarm); a sample beyond a bound is refused, with the reason.
#include <catch2/catch.hpp>

#include <algorithm>
#include <string>

#include "flockmap/dds/convert.hpp"
#include "flockmap/runtime/process.hpp"
#include "flockmap/scenario/scenario.hpp"
#include "flockmap/sim/swarm.hpp"

using namespace flockmap;
namespace fdd = flockmap::dds;  // not eprosima's

namespace {

// Sends every published sample through to_wire and from_wire as a receiver would.
class Receiver final : public sim::Tap {
 public:
  explicit Receiver(const fdd::Limits& l) : limits_(l) {}
  void on(const protocol::Pose& m) override { take(m); }
  void on(const protocol::Iterate& m) override {
    take(m);
    for (const auto& c : m.cells) highest_iterate = std::max(highest_iterate, c.y);
  }
  void on(const protocol::LeaderCommand& m) override { take(m); }
  void on(const protocol::RoleAnnouncement& m) override { take(m); }
  void on(const protocol::LeaderState& m) override { take(m); }
  void on(const protocol::MeasurementReport& m) override { take(m); }
  void on(const protocol::EstimateReport& m) override {
    take(m);
    for (const auto& c : m.cells) {
      closest_estimate = std::max(closest_estimate, c.confidence / limits_.max_confidence(m.step));
    }
  }

  std::uint64_t taken = 0, refused = 0;
  std::string first_refusal;
  double highest_iterate = 0.0;   ///< the largest confidence iterate sent
  double closest_estimate = 0.0;  ///< the largest fused confidence, as a fraction of its bound

 private:
  template <class Msg>
  void take(const Msg& m) {
    static thread_local typename fdd::WireOf<Msg>::type w;  // see fdd::to_wire
    fdd::to_wire(m, w);
    Msg out;
    const std::string why = fdd::from_wire(w, limits_, out);
    ++taken;
    if (!why.empty() && refused++ == 0) first_refusal = why;
  }
  fdd::Limits limits_;
};

struct Variant {
  const char* name;
  core::WeightDesign weights;
  core::TemporalMode temporal;
  int sense_every;  ///< 0: the scenario's
  bool unequal_ranges;
};

}  // namespace

TEST_CASE("every sample of a genuine swarm is within the receivers' physical bounds",
          "[bounds]") {
  const Variant variants[] = {
      {"the paper scenario (ratio consensus, sensing every 10 steps)", core::WeightDesign::ratio,
       core::TemporalMode::weighted, 0, false},
      {"weight design 1, sensing every step", core::WeightDesign::wd1,
       core::TemporalMode::weighted, 1, false},
      {"weight design 2, normal average", core::WeightDesign::wd2, core::TemporalMode::average, 1,
       false},
      {"ratio, sensing every 3 steps, unequal ranges", core::WeightDesign::ratio,
       core::TemporalMode::weighted, 3, true},
  };
  for (const Variant& v : variants) {
    scenario::Scenario s = scenario::builtin_paper_scenario();
    scenario::Overrides o;
    o.weights = v.weights;
    o.temporal = v.temporal;
    scenario::apply_overrides(s, o);
    if (v.sense_every > 0) s.agents.sense_every = v.sense_every;
    if (v.unequal_ranges) {
      s.agents.sensing_range.clear();
      for (int i = 0; i < s.agents.count; ++i) s.agents.sensing_range.push_back(1.6 + 0.2 * i);
    }
    const fdd::Limits limits = runtime::limits_of(s);
    REQUIRE(limits.physical());
    Receiver receiver(limits);
    sim::InProcessSwarm swarm(s, {});
    swarm.hub().set_tap(&receiver);
    swarm.run();
    INFO(v.name << ": first refusal: " << receiver.first_refusal);
    CHECK(receiver.taken > 100000);
    CHECK(receiver.refused == 0);
    // The bounds are not vacuous: genuine values come within a factor of them.
    CHECK(receiver.highest_iterate > 0.0);
    CHECK(receiver.highest_iterate <= limits.max_step_confidence);
    CHECK(receiver.closest_estimate > 0.0);
    CHECK(receiver.closest_estimate <= 1.0);
    WARN(v.name << ": " << receiver.taken << " samples; largest confidence iterate "
                << receiver.highest_iterate << " of at most " << limits.max_step_confidence
                << "; fused confidence up to " << receiver.closest_estimate
                << " of its bound at the step");
  }
}

namespace {

fdd::Limits paper_limits() { return runtime::limits_of(scenario::builtin_paper_scenario()); }

wire::Iterate iterate(const fdd::Limits& l) {
  wire::Iterate w;
  w.agent(2);
  w.step(40);
  w.round(0);
  w.degree(0);
  w.sensing_range(l.sensing_range[2]);
  w.cells({10});
  w.x({1.0});
  w.y({1.0});
  w.variance({0.5});
  return w;
}

}  // namespace

TEST_CASE("a sample beyond a physical bound is refused, naming the bound", "[bounds]") {
  const fdd::Limits l = paper_limits();
  protocol::Iterate it;
  REQUIRE(fdd::from_wire(iterate(l), l, it).empty());

  SECTION("an iterate's confidence above what one step's consensus can reach") {
    wire::Iterate w = iterate(l);
    w.y({l.max_step_confidence * 1.001});
    CHECK(fdd::from_wire(w, l, it).find("confidence iterate") != std::string::npos);
    w.y({l.max_step_confidence});
    CHECK(fdd::from_wire(w, l, it).empty());
  }
  SECTION("a sensing range other than the scenario's") {
    wire::Iterate w = iterate(l);
    w.sensing_range(l.sensing_range[2] * 2);
    CHECK(fdd::from_wire(w, l, it).find("sensing range") != std::string::npos);
  }
  SECTION("a variance outside the measurement model's range") {
    wire::Iterate w = iterate(l);
    w.variance({l.min_variance(2) * 0.5});
    CHECK(fdd::from_wire(w, l, it).find("variance") != std::string::npos);
    w.variance({l.max_variance(2) * 1.01});
    CHECK(fdd::from_wire(w, l, it).find("variance") != std::string::npos);
    w.variance({0.0});  // not observed by the sender
    CHECK(fdd::from_wire(w, l, it).empty());
  }
  SECTION("a measurement's variance") {
    wire::MeasurementReport w;
    w.agent(1);
    w.step(0);
    w.cells({3});
    w.value({0.7});
    w.variance({l.min_variance(1)});
    protocol::MeasurementReport m;
    CHECK(fdd::from_wire(w, l, m).empty());
    w.variance({l.min_variance(1) / 10});
    CHECK(fdd::from_wire(w, l, m).find("variance") != std::string::npos);
  }
  SECTION("a fused confidence above what the sensing steps so far can give") {
    wire::EstimateReport w;
    w.agent(4);
    w.step(99);
    w.cells({3, 4});
    w.estimate({0.5, 0.5});
    w.confidence({1.0, l.max_confidence(99)});
    protocol::EstimateReport e;
    CHECK(fdd::from_wire(w, l, e).empty());
    w.confidence({1.0, l.max_confidence(99) * 1.001});
    CHECK(fdd::from_wire(w, l, e).find("confidence") != std::string::npos);
    w.confidence({1e300, 1.0});  // the one sample that would have owned the map's cell
    CHECK(fdd::from_wire(w, l, e).find("confidence") != std::string::npos);
  }
}
