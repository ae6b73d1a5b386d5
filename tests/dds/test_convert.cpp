// The receiver's checks of wire samples (no DDS participant: conversion only).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "flockmap/dds/convert.hpp"

using namespace flockmap;

namespace {

dds::Limits limits() {
  dds::Limits l;
  l.agents = 7;
  l.cells = 100;
  l.rounds = 20;
  l.steps = 1000;
  l.track_every = 10;
  return l;
}

std::vector<protocol::Pose> track(core::AgentId a, core::Step first, int n) {
  std::vector<protocol::Pose> out;
  for (int i = 0; i < n; ++i) {
    // Values with all their bits: a track must carry doubles exactly.
    protocol::Pose p;
    p.agent = a;
    p.step = first + i;
    p.q = {0.1 * i + 1.0 / 3.0, -2.0 / 7.0};
    p.p = {std::sqrt(2.0), -1e-300};
    p.informed = i % 2 == 0;
    out.push_back(p);
  }
  return out;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

TEST_CASE("a pose track goes over the wire and back bit for bit", "[dds][convert]") {
  const auto in = track(3, 41, 10);
  wire::PoseTrack w;
  dds::to_wire(in, w);
  std::vector<protocol::Pose> out;
  REQUIRE(dds::from_wire(w, limits(), out).empty());
  REQUIRE(out.size() == in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    CHECK(out[i].agent == 3);
    CHECK(out[i].step == in[i].step);
    CHECK(same_bits(out[i].q.x(), in[i].q.x()));
    CHECK(same_bits(out[i].q.y(), in[i].q.y()));
    CHECK(same_bits(out[i].p.x(), in[i].p.x()));
    CHECK(same_bits(out[i].p.y(), in[i].p.y()));
    CHECK(out[i].informed == in[i].informed);
  }
  // The object is reused by senders: a shorter track after a longer one leaves nothing behind.
  dds::to_wire(track(3, 51, 2), w);
  REQUIRE(dds::from_wire(w, limits(), out).empty());
  CHECK(out.size() == 2);
  CHECK(out.back().step == 52);
}

TEST_CASE("malformed pose tracks are refused with the reason", "[dds][convert]") {
  wire::PoseTrack w;
  std::vector<protocol::Pose> out;
  auto refused = [&](const char* part) {
    const std::string why = dds::from_wire(w, limits(), out);
    INFO(why);
    return why.find(part) != std::string::npos;
  };
  dds::to_wire(track(3, 0, 3), w);
  w.vx().pop_back();
  CHECK(refused("mismatched length"));

  dds::to_wire(track(3, 0, 3), w);
  w.informed().push_back(true);
  CHECK(refused("mismatched length"));

  dds::to_wire(track(3, 0, 11), w);  // longer than track_every
  CHECK(refused("a track of 11 poses"));

  dds::to_wire(track(3, 0, 1), w);
  for (auto* v : {&w.x(), &w.y(), &w.vx(), &w.vy()}) v->clear();
  w.informed().clear();
  CHECK(refused("a track of 0 poses"));

  dds::to_wire(track(3, 995, 10), w);  // runs past the last step, 999
  CHECK(refused("step 1004 outside"));

  dds::to_wire(track(9, 0, 3), w);
  CHECK(refused("agent id 9 outside"));

  dds::to_wire(track(3, 0, 3), w);
  w.y()[1] = std::numeric_limits<double>::quiet_NaN();
  CHECK(refused("not finite"));

  // A first step near the largest int64: refused for it, its last step never computed (that
  // sum overflowed, undefined behaviour, before the first step was checked).
  dds::to_wire(track(3, 0, 3), w);
  w.first_step(std::numeric_limits<std::int64_t>::max() - 1);
  CHECK(refused("step 9223372036854775806 outside"));
}

TEST_CASE("iterates and measurements come only at sensing steps", "[dds][convert]") {
  dds::Limits l = limits();
  l.sense_every = 5;
  protocol::Iterate it;
  it.agent = 2;
  it.step = 10;
  it.round = 3;
  wire::Iterate wi;
  protocol::Iterate back;
  dds::to_wire(it, wi);
  CHECK(dds::from_wire(wi, l, back).empty());
  it.step = 11;
  dds::to_wire(it, wi);
  CHECK(dds::from_wire(wi, l, back).find("not a sensing step") != std::string::npos);

  protocol::MeasurementReport m;
  m.agent = 2;
  m.step = 15;
  m.cells = {{4, 0.5, 0.1}};
  wire::MeasurementReport wm;
  protocol::MeasurementReport mback;
  dds::to_wire(m, wm);
  CHECK(dds::from_wire(wm, l, mback).empty());
  m.step = 16;
  dds::to_wire(m, wm);
  CHECK(dds::from_wire(wm, l, mback).find("not a sensing step") != std::string::npos);
}

TEST_CASE("a reused wire object carries no cells of an earlier sample", "[dds][convert]") {
  protocol::EstimateReport big{2, 10, {{1, 0.5, 1.0}, {2, 0.25, 2.0}, {5, 1.0, 3.0}}};
  protocol::EstimateReport small{2, 20, {{7, 0.75, 1.0}}};
  wire::EstimateReport w;
  dds::to_wire(big, w);
  dds::to_wire(small, w);
  protocol::EstimateReport out;
  REQUIRE(dds::from_wire(w, limits(), out).empty());
  REQUIRE(out.cells.size() == 1);
  CHECK(out.cells[0].cell == 7);
  CHECK(out.step == 20);
}

TEST_CASE("a pose carries its view and membership changes; tracks carry their union",
          "[dds][convert][membership]") {
  protocol::Pose in = track(3, 41, 1).front();
  in.view = {0x7f};
  in.changes = {{2, false, 44}, {6, true, 50}};
  wire::Pose w;
  dds::to_wire(in, w);
  protocol::Pose out;
  REQUIRE(dds::from_wire(w, limits(), out).empty());
  CHECK(out.view == in.view);
  CHECK(out.changes == in.changes);

  auto t = track(3, 41, 3);
  t[0].changes = {{2, false, 44}};
  t[2].changes = {{2, false, 44}, {6, true, 50}};
  wire::PoseTrack wt;
  dds::to_wire(t, wt);
  CHECK(wt.change_agent().size() == 2);
  std::vector<protocol::Pose> poses;
  REQUIRE(dds::from_wire(wt, limits(), poses).empty());
  for (const auto& p : poses) CHECK(p.changes == in.changes);
}

TEST_CASE("malformed membership fields are refused with the reason",
          "[dds][convert][membership]") {
  protocol::Pose in = track(3, 41, 1).front();
  in.changes = {{2, false, 44}};
  wire::Pose w;
  protocol::Pose out;
  auto refused = [&](const char* part) {
    const std::string why = dds::from_wire(w, limits(), out);
    INFO(why);
    return why.find(part) != std::string::npos;
  };
  dds::to_wire(in, w);
  w.change_join().push_back(true);
  CHECK(refused("mismatched length"));
  dds::to_wire(in, w);
  w.change_agent()[0] = 7;
  CHECK(refused("membership change of agent id 7 outside"));
  dds::to_wire(in, w);
  w.change_effective()[0] = -5;
  CHECK(refused("membership change at step -5"));
  dds::to_wire(in, w);
  w.view({1, 2});  // 7 agents fit in one byte
  CHECK(refused("a view of 2 bytes"));

  protocol::Iterate it{3, 5, 0, 2, {1, 4}, {0, 6}, 1.0, {}};
  wire::Iterate wi;
  dds::to_wire(it, wi);
  protocol::Iterate back;
  REQUIRE(dds::from_wire(wi, limits(), back).empty());
  CHECK(back.neighbours == it.neighbours);
  CHECK(back.without == it.without);
  wi.neighbours({4, 1});
  CHECK(dds::from_wire(wi, limits(), back).find("not ascending") != std::string::npos);
  wi.neighbours({1});
  CHECK(dds::from_wire(wi, limits(), back).find("neighbour list of 1 for degree 2") !=
        std::string::npos);
  // The members it leaves out: named once each, in order, never itself.
  dds::to_wire(it, wi);
  wi.without({6, 0});
  CHECK(dds::from_wire(wi, limits(), back).find("left out not ascending") != std::string::npos);
  wi.without({3});
  CHECK(dds::from_wire(wi, limits(), back).find("leaves itself out") != std::string::npos);
  wi.without({9});
  CHECK(dds::from_wire(wi, limits(), back).find("agent left out id 9 outside") !=
        std::string::npos);
  wi.without({0, 1, 2, 4, 5, 6, 7});
  CHECK(dds::from_wire(wi, limits(), back).find("too many left out") != std::string::npos);
}

TEST_CASE("a participant's user data carries its protocol version and scenario hash",
          "[dds][user_data]") {
  const std::uint64_t h = dds::scenario_hash("name: paper\n");
  CHECK(h != dds::scenario_hash("name: paper2\n"));
  const std::string text = dds::participant_user_data(4, h);
  CHECK(text.rfind("flockmap protocol=4 scenario=", 0) == 0);
  std::uint32_t protocol = 0;
  std::uint64_t hash = 0;
  REQUIRE(dds::parse_participant_user_data({text.begin(), text.end()}, protocol, hash));
  CHECK(protocol == 4);
  CHECK(hash == h);
  auto reads = [&](const std::string& s) {
    return dds::parse_participant_user_data({s.begin(), s.end()}, protocol, hash);
  };
  CHECK_FALSE(reads(""));                                       // a tool announces nothing
  CHECK_FALSE(reads("flockmap protocol=3"));                    // cut short
  CHECK_FALSE(reads(text + " extra"));                          // more than the form
  CHECK_FALSE(reads("someone protocol=3 scenario=0123456789abcdef"));
  CHECK_FALSE(reads(std::string(200, 'x')));
}

TEST_CASE("handovers of the informed role travel in commands, poses and tracks",
          "[dds][convert][handover]") {
  const std::vector<protocol::Handover> handovers = {{4, 2, 204}, {5, -1, 230}};
  protocol::LeaderCommand c;
  c.recipient = 4;
  c.step = 201;
  c.q = {1.0 / 3.0, 2.0};
  c.handovers = handovers;
  wire::LeaderCommand wc;
  dds::to_wire(c, wc);
  protocol::LeaderCommand back;
  REQUIRE(dds::from_wire(wc, limits(), back).empty());
  CHECK(back.handovers == handovers);
  CHECK(back.recipient == 4);
  CHECK(same_bits(back.q.x(), c.q.x()));
  // A reused wire object carries no handover of an earlier command.
  c.handovers.clear();
  dds::to_wire(c, wc);
  REQUIRE(dds::from_wire(wc, limits(), back).empty());
  CHECK(back.handovers.empty());

  protocol::Pose in = track(3, 202, 1).front();
  in.handovers = handovers;
  wire::Pose w;
  dds::to_wire(in, w);
  protocol::Pose out;
  REQUIRE(dds::from_wire(w, limits(), out).empty());
  CHECK(out.handovers == handovers);

  auto t = track(3, 201, 3);
  t[0].handovers = {handovers[0]};
  t[1].handovers = handovers;
  wire::PoseTrack wt;
  dds::to_wire(t, wt);
  CHECK(wt.handover_from().size() == 2);
  std::vector<protocol::Pose> poses;
  REQUIRE(dds::from_wire(wt, limits(), poses).empty());
  for (const auto& p : poses) CHECK(p.handovers == handovers);

  // Malformed: refused with the reason.
  auto refused = [&](const char* part) {
    const std::string why = dds::from_wire(w, limits(), out);
    INFO(why);
    return why.find(part) != std::string::npos;
  };
  dds::to_wire(in, w);
  w.handover_at().push_back(300);
  CHECK(refused("handover sequences of mismatched length"));
  dds::to_wire(in, w);
  w.handover_from()[0] = 9;
  CHECK(refused("handover from agent id 9 outside"));
  dds::to_wire(in, w);
  w.handover_to()[0] = -2;
  CHECK(refused("handover to agent id -2 outside"));
  dds::to_wire(in, w);
  w.handover_at()[1] = 5000;
  CHECK(refused("handover at step 5000"));
  dds::to_wire(c, wc);
  wc.handover_from({1});
  CHECK(dds::from_wire(wc, limits(), back).find("mismatched length") != std::string::npos);
}

TEST_CASE("cell sequences shorter or longer than their cell ids are refused", "[dds][convert]") {
  // What fuzz_wire_iterate, _measurement and _estimate found at once with the length check
  // removed: the per-cell loops read past a shorter sequence.
  const dds::Limits l = limits();
  protocol::Iterate it;
  it.agent = 2;
  it.step = 10;
  it.round = 3;
  it.cells = {{4, 0.5, 1.0, 0.1}, {9, 0.25, 2.0, 0.2}};
  wire::Iterate wi;
  protocol::Iterate iback;
  for (int seq = 0; seq < 3; ++seq) {
    for (const bool shorter : {true, false}) {
      dds::to_wire(it, wi);
      REQUIRE(dds::from_wire(wi, l, iback).empty());
      std::vector<double>& v = seq == 0 ? wi.x() : seq == 1 ? wi.y() : wi.variance();
      if (shorter) {
        v.pop_back();
      } else {
        v.push_back(0.5);
      }
      CHECK(dds::from_wire(wi, l, iback).find("mismatched length") != std::string::npos);
    }
  }

  protocol::MeasurementReport m{2, 10, {{4, 0.5, 0.1}, {9, 0.25, 0.2}}};
  wire::MeasurementReport wm;
  protocol::MeasurementReport mback;
  dds::to_wire(m, wm);
  REQUIRE(dds::from_wire(wm, l, mback).empty());
  wm.variance().pop_back();
  CHECK(dds::from_wire(wm, l, mback).find("mismatched length") != std::string::npos);
  dds::to_wire(m, wm);
  wm.value().push_back(1.0);
  CHECK(dds::from_wire(wm, l, mback).find("mismatched length") != std::string::npos);

  protocol::EstimateReport e{2, 10, {{4, 0.5, 1.0}, {9, 0.25, 2.0}}};
  wire::EstimateReport we;
  protocol::EstimateReport eback;
  dds::to_wire(e, we);
  REQUIRE(dds::from_wire(we, l, eback).empty());
  we.confidence().pop_back();
  CHECK(dds::from_wire(we, l, eback).find("mismatched length") != std::string::npos);
  dds::to_wire(e, we);
  we.estimate().push_back(1.0);
  CHECK(dds::from_wire(we, l, eback).find("mismatched length") != std::string::npos);
}
