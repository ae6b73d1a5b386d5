// The QoS of flockmap's writers (common/src/dds/bus_impl.cpp, writer_qos): what the swarm's
// measured costs and the known Fast DDS 2.9.1 faults depend on.
#include <cstdint>

#include <catch2/catch.hpp>

#include "bus_impl.hpp"
#include "flockmap/dds/topics.hpp"

namespace fdd = flockmap::dds;  // not eprosima's

namespace {
constexpr const char* kTopics[] = {fdd::kPoseTopic, fdd::kConsensusTopic, fdd::kTrackTopic};

// The QoS flockmap gives a writer of `topic` in a swarm of `agents` (2 consensus rounds).
auto qos_of(const char* topic, int agents, double heartbeat_seconds) {
  fdd::Limits limits;
  limits.agents = agents;
  limits.rounds = 2;
  return fdd::writer_qos(fdd::qos_plan(topic, limits), agents, heartbeat_seconds);
}
}  // namespace

TEST_CASE("writers heartbeat at the period asked for and answer a NACK at once") {
  for (const char* topic : kTopics) {
    INFO(topic);
    for (double period : {0.02, 0.1}) {
      const auto q = qos_of(topic, 7, period);
      CHECK(q.reliable_writer_qos().times.heartbeatPeriod.to_ns() ==
            static_cast<std::int64_t>(period * 1e9 + 0.5));
      CHECK(q.reliable_writer_qos().times.nackResponseDelay.to_ns() == 0);
    }
  }
}

TEST_CASE("writers keep the heartbeat beside each sample") {
  // Turned off, Fast DDS 2.9.1 aborted under --secure (docs/SECURITY.md, "Known problem: Fast
  // DDS aborts with the heartbeat piggyback off"), and each of four whole-suite runs with it
  // off (three on plain swarms only) had a test fail (docs/LOCALITY.md, "One acknowledgement per heartbeat
  // period").
  for (const char* topic : kTopics) {
    INFO(topic);
    CHECK_FALSE(qos_of(topic, 50, 0.1).reliable_writer_qos().disable_heartbeat_piggyback);
  }
}
