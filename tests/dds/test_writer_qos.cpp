// The QoS of flockmap's writers (common/src/dds/bus_impl.cpp, writer_qos): what the swarm's
// measured costs and the known Fast DDS 2.9.1 faults depend on.
#include <catch2/catch.hpp>

#include "bus_impl.hpp"
#include "flockmap/dds/topics.hpp"

namespace fdd = flockmap::dds;  // not eprosima's

TEST_CASE("a plain swarm's writers ask for acknowledgements once a heartbeat period") {
  fdd::Limits limits;
  limits.agents = 7;
  limits.rounds = 2;
  for (const char* topic : {fdd::kPoseTopic, fdd::kConsensusTopic, fdd::kTrackTopic}) {
    const auto q = fdd::writer_qos(fdd::qos_plan(topic, limits), limits.agents, 0.02, false);
    INFO(topic);
    CHECK(q.reliable_writer_qos().disable_heartbeat_piggyback);
    CHECK(q.reliable_writer_qos().times.heartbeatPeriod.to_ns() == 20'000'000);
    CHECK(q.reliable_writer_qos().times.nackResponseDelay.to_ns() == 0);
  }
}

TEST_CASE("a secure swarm's writers keep the heartbeat beside each sample") {
  // Without it Fast DDS 2.9.1 aborted under RTPS protection (docs/SECURITY.md, "Known
  // problem: Fast DDS aborts with the heartbeat piggyback off").
  fdd::Limits limits;
  limits.agents = 7;
  limits.rounds = 2;
  for (const char* topic : {fdd::kPoseTopic, fdd::kConsensusTopic, fdd::kTrackTopic}) {
    const auto q = fdd::writer_qos(fdd::qos_plan(topic, limits), limits.agents, 0.1, true);
    INFO(topic);
    CHECK_FALSE(q.reliable_writer_qos().disable_heartbeat_piggyback);
    CHECK(q.reliable_writer_qos().times.heartbeatPeriod.to_ns() == 100'000'000);
  }
}
