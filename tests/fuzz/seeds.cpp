// Writes the seed corpus of the wire fuzz targets: valid samples of every topic, serialised
// by the generated type support as a writer does, each accepted by the receive path
// (checked here: a seed that the checks refuse would seed nothing past them).
// usage: fuzz_seeds OUT_DIR   (writes OUT_DIR/<target>/seed-N; tests/fuzz/CMakeLists.txt runs
// it at build time)
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "receive.hpp"

namespace fs = std::filesystem;
using namespace flockmap;
namespace fdd = flockmap::dds;  // not the global ::dds of Fast DDS's headers

namespace {

int failures = 0;

template <class PubSub, class Wire>
void write(const fs::path& dir, int n, Wire& w) {
  auto& type = fuzz::registered_type<PubSub>();  // what a reader takes it with
  const std::vector<std::uint8_t> bytes = fuzz::serialize(type, w);
  Wire back;
  if (bytes.empty() || !fuzz::deserialize(type, bytes.data(), bytes.size(), back)) {
    std::cerr << "fuzz_seeds: " << dir << " seed " << n << " does not deserialise\n";
    ++failures;
    return;
  }
  fs::create_directories(dir);
  std::ofstream out(dir / ("seed-" + std::to_string(n)), std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

// A regression input: bytes the type support must refuse without throwing (guarded.hpp).
void write_raw(const fs::path& dir, const std::string& name, const std::vector<std::uint8_t>& b) {
  fs::create_directories(dir);
  std::ofstream out(dir / name, std::ios::binary);
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

// A seed must pass the checks of its topic (from_wire says "" for it).
template <class Wire, class Msg>
void accepted(const std::string& what, const Wire& w) {
  Msg m;
  const std::string why = fdd::from_wire(w, fuzz::paper_limits(), m);
  if (!why.empty()) {
    std::cerr << "fuzz_seeds: the " << what << " seed is refused: " << why << "\n";
    ++failures;
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: fuzz_seeds OUT_DIR\n";
    return 2;
  }
  const fs::path out = argv[1];
  const fdd::Limits& l = fuzz::paper_limits();
  const int cells = l.cells;

  for (int n = 0; n < 3; ++n) {
    wire::Pose w;
    w.agent(n);
    w.step(10 * n);
    w.q().x(0.5 * n);
    w.q().y(-4.0);
    w.p().x(0.1);
    w.p().y(0.02 * n);
    w.informed(n == 1);
    w.view(std::vector<std::uint8_t>(static_cast<std::size_t>(l.agents + 7) / 8, 0x7f));
    if (n > 0) {
      w.change_agent({n});
      w.change_join({n == 2});
      w.change_effective({20 * n});
      w.handover_from({0});
      w.handover_to({n == 2 ? -1 : 1});
      w.handover_at({30});
    }
    accepted<wire::Pose, protocol::Pose>("pose", w);
    write<wire::PosePubSubType>(out / "wire_pose", n, w);
  }
  {
    // What the fuzzer found first: a boolean byte other than 0 or 1 (and a bad encapsulation)
    // made the generated type support throw.
    wire::Pose w;
    w.informed(false);
    wire::PosePubSubType type;
    std::vector<std::uint8_t> plain = fuzz::serialize(type, w);
    w.informed(true);
    std::vector<std::uint8_t> bytes = fuzz::serialize(type, w);
    std::size_t at = 0;
    while (at < bytes.size() && bytes[at] == plain[at]) ++at;
    if (at < bytes.size()) bytes[at] = 2;
    write_raw(out / "wire_pose", "regression-bool-byte-2", bytes);
    bytes[0] = 0x7f;
    write_raw(out / "wire_pose", "regression-bad-encapsulation", bytes);
  }
  for (int n = 0; n < 2; ++n) {
    wire::PoseTrack w;
    w.agent(n + 1);
    w.first_step(4 * n);
    const std::size_t len = n == 0 ? 1 : static_cast<std::size_t>(l.track_every);
    for (std::size_t i = 0; i < len; ++i) {
      w.x().push_back(0.1 * static_cast<double>(i));
      w.y().push_back(-4.0);
      w.vx().push_back(0.2);
      w.vy().push_back(0.0);
      w.informed().push_back(i % 2 == 0);
    }
    if (n == 1) {
      w.change_agent({3});
      w.change_join({false});
      w.change_effective({12});
      w.handover_from({1});
      w.handover_to({4});
      w.handover_at({9});
    }
    accepted<wire::PoseTrack, std::vector<protocol::Pose>>("track", w);
    write<wire::PoseTrackPubSubType>(out / "wire_track", n, w);
  }
  for (int n = 0; n < 2; ++n) {
    wire::Iterate w;
    w.agent(2);
    w.step(n * l.sense_every * 3);
    w.round(n);
    w.degree(2);
    w.neighbours({1, 3});
    if (n == 1) w.without({0});  // one member it went on without
    w.sensing_range(l.sensing_range[2]);  // the scenario's (a physical bound)
    for (int c = 5; c < 5 + 4 * (n + 1) && c < cells; ++c) {
      w.cells().push_back(c);
      w.x().push_back(0.25 * c);
      w.y().push_back(0.5);
      w.variance().push_back(n == 0 ? 0.0 : 0.01);
    }
    accepted<wire::Iterate, protocol::Iterate>("iterate", w);
    write<wire::IteratePubSubType>(out / "wire_iterate", n, w);
  }
  for (int n = 0; n < 2; ++n) {
    wire::LeaderCommand w;
    w.recipient(n);
    w.step(7 * n);
    w.q().x(1.0);
    w.q().y(2.0);
    w.p().x(0.4);
    w.p().y(0.0);
    if (n == 1) {
      w.handover_from({0});
      w.handover_to({3});
      w.handover_at({50});
    }
    accepted<wire::LeaderCommand, protocol::LeaderCommand>("leader command", w);
    write<wire::LeaderCommandPubSubType>(out / "wire_leader_command", n, w);
  }
  for (int n = 0; n < 2; ++n) {
    wire::RoleAnnouncement w;
    w.agent(n);
    w.step(n == 0 ? 0 : 100);
    w.join_at(n == 0 ? -1 : 120);
    accepted<wire::RoleAnnouncement, protocol::RoleAnnouncement>("role", w);
    write<wire::RoleAnnouncementPubSubType>(out / "wire_role", n, w);
  }
  {
    wire::LeaderState w;
    w.step(42);
    w.q().x(-3.0);
    w.q().y(-4.5);
    w.p().x(0.4);
    w.p().y(0.0);
    w.informed({0, 1});
    w.progress(0.125);
    accepted<wire::LeaderState, protocol::LeaderState>("leader state", w);
    write<wire::LeaderStatePubSubType>(out / "wire_leader_state", 0, w);
  }
  for (int n = 0; n < 2; ++n) {
    wire::MeasurementReport w;
    w.agent(n);
    w.step(n * l.sense_every);
    for (int c = 0; c < 6 && c < cells; ++c) {
      w.cells().push_back(c * 3);
      w.value().push_back(std::sin(c));
      w.variance().push_back(0.05);
    }
    accepted<wire::MeasurementReport, protocol::MeasurementReport>("measurement", w);
    write<wire::MeasurementReportPubSubType>(out / "wire_measurement", n, w);
  }
  for (int n = 0; n < 2; ++n) {
    wire::EstimateReport w;
    w.agent(n + 3);
    w.step(n * 5);
    for (int c = 0; c < 6 && c < cells; ++c) {
      w.cells().push_back(c + 10);
      w.estimate().push_back(0.3 * c);
      w.confidence().push_back(2.0 + c);
    }
    accepted<wire::EstimateReport, protocol::EstimateReport>("estimate", w);
    write<wire::EstimateReportPubSubType>(out / "wire_estimate", n, w);
  }
  {
    wire::ProcessConfig w;
    w.name("flockmap-leader");
    w.version(wire::PROTOCOL_VERSION);
    w.scenario(scenario::to_yaml(scenario::builtin_paper_scenario()));
    w.scenario_hash(fdd::scenario_hash(w.scenario()));
    write<wire::ProcessConfigPubSubType>(out / "wire_config", 0, w);
    w.name("flockmap-agent-3");
    w.scenario("name: x\n");
    write<wire::ProcessConfigPubSubType>(out / "wire_config", 1, w);
  }
  {
    wire::GlobalMap w;
    w.version(wire::PROTOCOL_VERSION);
    w.step(99);
    w.steps(l.steps);
    w.x_min(-5.5);
    w.y_min(-5.0);
    w.spacing(0.5);
    w.nx(3);
    w.ny(2);
    w.estimate({0.1, NAN, 0.3, 0.4, NAN, 0.6});
    w.confidence({1.0, 0.0, 2.0, 3.0, 0.0, 4.0});
    w.coverage(4.0 / 6.0);
    w.rmse(NAN);
    write<wire::GlobalMapPubSubType>(out / "wire_map", 0, w);
  }
  if (failures > 0) return 1;
  std::cout << "fuzz_seeds: wrote the seed corpus in " << out.string() << "\n";
  return 0;
}
