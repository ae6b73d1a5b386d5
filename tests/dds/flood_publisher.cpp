// A flood: a participant with an agent's name that no running agent has (an id a swarm keeps
// for agents that join, agents.capacity) writes, as fast as it can, iterates of far-future
// steps that name every agent, each a different key, with every cell; and every eighth one
// longer than any genuine sample. A receiver that held what it was sent would grow with it.
//
// usage: flood_publisher DOMAIN SECONDS ID AGENTS CELLS ROUNDS FIRST_STEP STEPS EVERY RANGE
// (AGENTS: the swarm's capacity; steps FIRST_STEP, FIRST_STEP + EVERY, ... below STEPS, the
// sensing steps; RANGE: agent ID's sensing range). Prints how many it wrote.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/publisher/qos/PublisherQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include "flockmap/dds/participant.hpp"
#include "flockmap/dds/topics.hpp"
#include "flockmapPubSubTypes.h"

using namespace eprosima::fastdds::dds;
namespace wire = flockmap::wire;

int main(int argc, char** argv) {
  if (argc != 11) {
    std::fprintf(stderr,
                 "usage: flood_publisher DOMAIN SECONDS ID AGENTS CELLS ROUNDS FIRST_STEP STEPS "
                 "EVERY RANGE\n");
    return 2;
  }
  flockmap::dds::DdsOptions o;
  o.domain = std::atoi(argv[1]);
  const double seconds = std::atof(argv[2]);
  const int id = std::atoi(argv[3]);
  const int agents = std::atoi(argv[4]);
  const int cells = std::atoi(argv[5]);
  const int rounds = std::atoi(argv[6]);
  const long long first = std::atoll(argv[7]);
  const long long steps = std::atoll(argv[8]);
  const long long every = std::atoll(argv[9]);
  const double range = std::atof(argv[10]);
  if (agents < 2 || cells < 1 || rounds < 1 || every < 1 || first < 0 || first >= steps) {
    std::fprintf(stderr, "flood_publisher: bad arguments\n");
    return 2;
  }
  o.participants = agents + 4;
  DomainParticipant* p =
      flockmap::dds::create_participant(o, "flockmap-agent-" + std::to_string(id), nullptr);
  // In the default partition and in every tile, where the agents read iterates (with
  // locality, docs/LOCALITY.md): a hostile peer is not bound to any.
  PublisherQos pq = PUBLISHER_QOS_DEFAULT;
  for (const char* partition : {"", "tile/*"}) pq.partition().push_back(partition);
  Publisher* pub = p->create_publisher(pq);
  DataWriterQos q = DATAWRITER_QOS_DEFAULT;
  q.reliability().kind = RELIABLE_RELIABILITY_QOS;
  q.durability().kind = TRANSIENT_LOCAL_DURABILITY_QOS;
  q.history().kind = KEEP_LAST_HISTORY_QOS;
  q.history().depth = 4;
  // What the agents' consensus reader asks for (QosPlan::asserted): without it a writer is not
  // matched with that reader at all (no other reader asks for more than the default).
  q.liveliness().kind = MANUAL_BY_TOPIC_LIVELINESS_QOS;
  q.liveliness().lease_duration = eprosima::fastrtps::Duration_t(flockmap::dds::kRunningLease);
  q.endpoint().history_memory_policy =
      eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  TypeSupport type(new wire::IteratePubSubType());
  type.register_type(p);
  Topic* topic =
      p->create_topic(flockmap::dds::kConsensusTopic, type.get_type_name(), TOPIC_QOS_DEFAULT);
  DataWriter* w = topic == nullptr ? nullptr : pub->create_datawriter(topic, q);
  if (w == nullptr) {
    std::fprintf(stderr, "flood_publisher: no writer\n");
    return 1;
  }

  wire::Iterate m;
  m.agent(id);
  m.round(0);
  for (int a = 0; a < agents; ++a) {
    if (a != id) m.neighbours().push_back(a);
  }
  m.degree(static_cast<std::int32_t>(m.neighbours().size()));
  m.sensing_range(range);
  std::vector<std::int32_t> all_cells(static_cast<std::size_t>(cells));
  for (int k = 0; k < cells; ++k) all_cells[static_cast<std::size_t>(k)] = k;
  std::vector<std::int32_t> too_many(static_cast<std::size_t>(cells) * 8);
  for (std::size_t k = 0; k < too_many.size(); ++k) too_many[k] = static_cast<std::int32_t>(k);

  long long sent = 0;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  for (long long k = 0; std::chrono::steady_clock::now() < end; ++k) {
    const bool oversized = k % 8 == 7;
    const std::vector<std::int32_t>& c = oversized ? too_many : all_cells;
    m.step(first + every * ((k / rounds) % ((steps - first + every - 1) / every)));
    m.round(static_cast<std::int32_t>(k % rounds));
    m.cells(c);
    m.x(std::vector<double>(c.size(), 0.5));
    m.y(std::vector<double>(c.size(), 1.0));
    m.variance(std::vector<double>(c.size(), 0.0));
    if (w->write(&m)) ++sent;
  }
  std::printf("flood_publisher: wrote %lld iterates\n", sent);
  DomainParticipantFactory::get_instance()->delete_participant(p);
  return 0;
}
