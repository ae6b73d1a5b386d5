// libFuzzer target for one topic's receive path (tests/fuzz/receive.hpp): arbitrary bytes as
// the CDR payload of a sample, deserialised by the generated type support, converted and
// checked as the readers of DdsBus do, and an accepted message handed to the failure detector
// and a mailbox (twice: the second is the repeat every reader may see). Built once per topic,
// FLOCKMAP_FUZZ_TOPIC naming the function below (tests/fuzz/CMakeLists.txt). A crash, a leak,
// a sanitizer report or an exception that leaves the type support is a finding (it would
// end the process: Fast DDS deserialises on its own threads, see guarded.hpp).
#include <cstddef>
#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

#include "receive.hpp"

namespace flockmap::fuzz {
namespace {

using dds::Limits;

// A converted message, as DdsBus's readers take it in: the failure detector hears of its
// agent, then the mailbox keeps it (a repeat is refused, never kept twice).
template <class Msg>
void take_in(const Msg& m, protocol::Mailbox& mailbox) {
  protocol::Mailbox::Put first = mailbox.put(m);
  protocol::Mailbox::Put again = mailbox.put(m);
  if (first != protocol::Mailbox::Put::added || again == protocol::Mailbox::Put::added) {
    // A fresh mailbox takes any accepted sample once, and only once (but for a join
    // request, of which it keeps the latest).
    if (!std::is_same_v<Msg, protocol::RoleAnnouncement>) __builtin_trap();
  }
}

template <class PubSub, class Wire, class Msg>
int fuzz_agent_topic(const std::uint8_t* data, std::size_t size) {
  auto& type = registered_type<PubSub>();  // the type support DdsBus registers
  // A fresh object for every input, not one reused as the readers do (bus_impl.hpp): in a
  // reused one, a read past a sequence's end stays inside the capacity an earlier input left,
  // where AddressSanitizer cannot see it (a sequence shorter than its parallel ones, with
  // check_cells' length check removed, went unnoticed that way).
  Wire w;
  if (!deserialize(type, data, size, w)) return 0;
  const Limits& l = paper_limits();
  Msg m;
  if (!dds::from_wire(w, l, m).empty()) return 0;
  dds::PeerTracker peers(-1, l.agents, l.steps);
  if constexpr (std::is_same_v<Msg, protocol::Iterate>) {
    peers.progressed(m.agent, m.step, m.round);
  } else if constexpr (std::is_same_v<Msg, protocol::Pose>) {
    peers.progressed(m.agent, m.step, -1);
  }
  peers.heard(m.agent);
  protocol::Mailbox mailbox;
  take_in(m, mailbox);
  return 0;
}

[[maybe_unused]] int pose(const std::uint8_t* d, std::size_t n) {
  return fuzz_agent_topic<wire::PosePubSubType, wire::Pose, protocol::Pose>(d, n);
}
[[maybe_unused]] int iterate(const std::uint8_t* d, std::size_t n) {
  return fuzz_agent_topic<wire::IteratePubSubType, wire::Iterate, protocol::Iterate>(d, n);
}
[[maybe_unused]] int role(const std::uint8_t* d, std::size_t n) {
  return fuzz_agent_topic<wire::RoleAnnouncementPubSubType, wire::RoleAnnouncement,
                          protocol::RoleAnnouncement>(d, n);
}
[[maybe_unused]] int measurement(const std::uint8_t* d, std::size_t n) {
  return fuzz_agent_topic<wire::MeasurementReportPubSubType, wire::MeasurementReport,
                          protocol::MeasurementReport>(d, n);
}
[[maybe_unused]] int estimate(const std::uint8_t* d, std::size_t n) {
  return fuzz_agent_topic<wire::EstimateReportPubSubType, wire::EstimateReport,
                          protocol::EstimateReport>(d, n);
}

[[maybe_unused]] int track(const std::uint8_t* d, std::size_t n) {
  auto& type = registered_type<wire::PoseTrackPubSubType>();
  wire::PoseTrack w;  // fresh: see fuzz_agent_topic
  if (!deserialize(type, d, n, w)) return 0;
  const Limits& l = paper_limits();
  std::vector<protocol::Pose> poses;
  if (!dds::from_wire(w, l, poses).empty()) return 0;
  if (poses.empty()) __builtin_trap();  // an accepted track has a pose (DdsBus reads front())
  dds::PeerTracker peers(-1, l.agents, l.steps);
  peers.progressed(poses.front().agent, poses.back().step, -1);
  protocol::Mailbox mailbox;
  for (const auto& p : poses) take_in(p, mailbox);
  return 0;
}

[[maybe_unused]] int leader_command(const std::uint8_t* d, std::size_t n) {
  auto& type = registered_type<wire::LeaderCommandPubSubType>();
  wire::LeaderCommand w;  // fresh: see fuzz_agent_topic
  if (!deserialize(type, d, n, w)) return 0;
  protocol::LeaderCommand m;
  if (!dds::from_wire(w, paper_limits(), m).empty()) return 0;
  protocol::Mailbox mailbox;
  take_in(m, mailbox);
  return 0;
}

[[maybe_unused]] int leader_state(const std::uint8_t* d, std::size_t n) {
  auto& type = registered_type<wire::LeaderStatePubSubType>();
  wire::LeaderState w;  // fresh: see fuzz_agent_topic
  if (!deserialize(type, d, n, w)) return 0;
  protocol::LeaderState m;
  if (!dds::from_wire(w, paper_limits(), m).empty()) return 0;
  protocol::Mailbox mailbox;
  take_in(m, mailbox);
  return 0;
}

// flockmap/config: DdsBus keeps the scenario text of an announcement of at most
// kMaxScenarioBytes, and a process compares it with its own (run_endpoint:
// scenario::first_difference).
[[maybe_unused]] int config(const std::uint8_t* d, std::size_t n) {
  auto& type = registered_type<wire::ProcessConfigPubSubType>();
  wire::ProcessConfig w;  // fresh: see fuzz_agent_topic
  if (!deserialize(type, d, n, w)) return 0;
  if (w.scenario().size() > dds::kMaxScenarioBytes) return 0;
  static const std::string own = scenario::to_yaml(scenario::builtin_paper_scenario());
  (void)scenario::first_difference(own, w.scenario());
  (void)dds::scenario_hash(w.scenario());
  return 0;
}

// flockmap/map: the leader reads only the step of the monitor's map.
[[maybe_unused]] int map(const std::uint8_t* d, std::size_t n) {
  auto& type = registered_type<wire::GlobalMapPubSubType>();
  wire::GlobalMap w;  // fresh: see fuzz_agent_topic
  if (!deserialize(type, d, n, w)) return 0;
  const bool in_range = w.step() >= 0 && w.step() < paper_limits().steps;
  (void)in_range;
  return 0;
}

}  // namespace
}  // namespace flockmap::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return flockmap::fuzz::FLOCKMAP_FUZZ_TOPIC(data, size);
}
