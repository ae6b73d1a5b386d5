// What a certificate lets a participant do in a secure swarm: with the certificate of NAME
// from a set of scripts/make-certs.sh, tries to create a writer (or a reader) of TOPIC in
// PARTITION. Fast DDS's access control decides (docs/SECURITY.md).
//
// usage: secure_writer DOMAIN DIR NAME write|read TOPIC PARTITION [SECONDS AGENT]
// Prints "created" (exit 0) or "refused" (exit 3); 2 on bad arguments, 1 if the participant
// cannot be created. With SECONDS and AGENT (write, TOPIC flockmap/pose only) it then writes,
// for SECONDS, poses that claim to be agent AGENT, steps 0 to 299 over and over, once a
// reader has matched.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/publisher/qos/PublisherQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/subscriber/qos/SubscriberQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "flockmap/dds/participant.hpp"
#include "flockmap/dds/topics.hpp"
#include "flockmapPubSubTypes.h"
#if FLOCKMAP_TYPE_OBJECTS
#include "flockmapTypeObject.h"
#endif

using namespace eprosima::fastdds::dds;
namespace wire = flockmap::wire;

namespace {

TopicDataType* type_of(const std::string& topic) {
  using namespace flockmap::dds;
  if (topic == kPoseTopic) return new wire::PosePubSubType();
  if (topic == kTrackTopic) return new wire::PoseTrackPubSubType();
  if (topic == kConsensusTopic) return new wire::IteratePubSubType();
  if (topic == kLeaderTopic) return new wire::LeaderCommandPubSubType();
  if (topic == kRoleTopic) return new wire::RoleAnnouncementPubSubType();
  if (topic == kLeaderStateTopic) return new wire::LeaderStatePubSubType();
  if (topic == kMeasurementTopic) return new wire::MeasurementReportPubSubType();
  if (topic == kEstimateTopic) return new wire::EstimateReportPubSubType();
  if (topic == kMapTopic) return new wire::GlobalMapPubSubType();
  if (topic == kConfigTopic) return new wire::ProcessConfigPubSubType();
  return nullptr;
}

// PARTITION may list several, separated by commas.
std::vector<std::string> split(const std::string& list) {
  std::vector<std::string> out;
  std::size_t from = 0;
  for (std::size_t comma; (comma = list.find(',', from)) != std::string::npos; from = comma + 1) {
    out.push_back(list.substr(from, comma - from));
  }
  out.push_back(list.substr(from));
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 7 && argc != 9) {
    std::fprintf(stderr,
                 "usage: secure_writer DOMAIN DIR NAME write|read TOPIC PARTITION[,PARTITION...] "
                 "[SECONDS AGENT]\n");
    return 2;
  }
  const std::string mode = argv[4], topic_name = argv[5], partition = argv[6];
  TopicDataType* t = type_of(topic_name);
  if (t == nullptr || (mode != "write" && mode != "read") ||
      (argc == 9 && (mode != "write" || topic_name != flockmap::dds::kPoseTopic))) {
    std::fprintf(stderr, "secure_writer: bad arguments\n");
    return 2;
  }
  flockmap::dds::DdsOptions o;
  o.domain = std::atoi(argv[1]);
  o.secure = argv[2];
  o.participants = 24;
  o.secure_identity = argv[3];  // under a name of its own: not a second flockmap-agent-2
#if FLOCKMAP_TYPE_OBJECTS
  registerflockmapTypes();
#endif
  DomainParticipant* p = nullptr;
  try {
    p = flockmap::dds::create_participant(o, "secure-writer-test", nullptr);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "secure_writer: %s\n", e.what());
    return 1;
  }
  TypeSupport type(t);
  type.register_type(p);
  Topic* topic = p->create_topic(topic_name, type.get_type_name(), TOPIC_QOS_DEFAULT);
  bool created = false;
  DataWriter* writer = nullptr;
  if (mode == "write") {
    PublisherQos pq = PUBLISHER_QOS_DEFAULT;
    for (const std::string& name : split(partition)) pq.partition().push_back(name.c_str());
    Publisher* pub = p->create_publisher(pq);
    DataWriterQos wq = DATAWRITER_QOS_DEFAULT;
    wq.reliability().kind = RELIABLE_RELIABILITY_QOS;
    wq.durability().kind = TRANSIENT_LOCAL_DURABILITY_QOS;
    wq.history().kind = KEEP_LAST_HISTORY_QOS;
    wq.history().depth = 16;
    writer = pub != nullptr ? pub->create_datawriter(topic, wq) : nullptr;
    created = writer != nullptr;
  } else {
    SubscriberQos sq = SUBSCRIBER_QOS_DEFAULT;
    for (const std::string& name : split(partition)) sq.partition().push_back(name.c_str());
    Subscriber* sub = p->create_subscriber(sq);
    created = sub != nullptr && sub->create_datareader(topic, DATAREADER_QOS_DEFAULT) != nullptr;
  }
  // The exit code is the verdict (Fast DDS's log thread writes to stdout too, and may write
  // a refusal into the middle of this line).
  std::printf("%s\n", created ? "created" : "refused");
  std::fflush(stdout);
  if (created && argc == 9) {
    const double seconds = std::atof(argv[7]);
    const int agent = std::atoi(argv[8]);
    // The handshakes take a while on a busy machine: write once some reader has matched
    // (60 s at most), and say how many had.
    PublicationMatchedStatus st;
    for (int i = 0; i < 600; ++i) {
      writer->get_publication_matched_status(st);
      if (st.current_count > 0) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    std::this_thread::sleep_for(std::chrono::seconds(2));
    writer->get_publication_matched_status(st);
    std::printf("matched %d readers\n", st.current_count);
    std::fflush(stdout);
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    for (long long k = 0; std::chrono::steady_clock::now() < end; ++k) {
      wire::Pose m;
      m.agent(agent);
      m.step(k % 300);
      wire::Vec2 v;
      v.x(50.0);
      v.y(50.0);
      m.q(v);
      m.p(v);
      writer->write(&m);
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
  p->delete_contained_entities();
  DomainParticipantFactory::get_instance()->delete_participant(p);
  return created ? 0 : 3;
}
