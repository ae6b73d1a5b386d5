// A hostile peer: publishes malformed samples (and well-formed ones that claim to be someone
// else) on every flockmap topic for a while. The swarm must count and ignore all of it.
//
// usage: chaos_publisher DOMAIN SECONDS AGENTS CELLS [NAME [chaos]]
// With NAME (for instance flockmap-agent-0) it is instead a squatter: a participant that takes
// that name and sends nothing, for SECONDS. With NAME and `chaos`, the hostile peer under that
// name: an impostor of a role (it has no certificate: a secure swarm never hears it).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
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
#if FLOCKMAP_TYPE_OBJECTS
#include "flockmapTypeObject.h"
#endif

using namespace eprosima::fastdds::dds;
namespace wire = flockmap::wire;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

wire::Vec2 vec(double x, double y) {
  wire::Vec2 v;
  v.x(x);
  v.y(y);
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 5 || argc > 7 || (argc == 7 && std::string(argv[6]) != "chaos")) {
    std::fprintf(stderr, "usage: chaos_publisher DOMAIN SECONDS AGENTS CELLS [NAME [chaos]]\n");
    return 2;
  }
  flockmap::dds::DdsOptions o;
  o.domain = std::atoi(argv[1]);
  const double seconds = std::atof(argv[2]);
  const int agents = std::atoi(argv[3]);
  const int cells = std::atoi(argv[4]);
  o.participants = agents + 4;
#if FLOCKMAP_TYPE_OBJECTS
  registerflockmapTypes();
#endif
  if (argc == 6) {
    DomainParticipant* squatter = flockmap::dds::create_participant(o, argv[5], nullptr);
    if (squatter == nullptr) return 1;
    std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
    DomainParticipantFactory::get_instance()->delete_participant(squatter);
    return 0;
  }
  DomainParticipant* p =
      flockmap::dds::create_participant(o, argc == 7 ? argv[5] : "flockmap-chaos", nullptr);
  // In the default partition, where most topics are read, and in the agents' pose partitions
  // (the beacons every agent reads, and every tile): a hostile peer is not bound to any.
  PublisherQos pq = PUBLISHER_QOS_DEFAULT;
  for (const char* partition : {"", "beacon", "tile/*"}) pq.partition().push_back(partition);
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
  std::map<std::string, DataWriter*> w;
  auto make = [&](const char* name, TopicDataType* t) {
    TypeSupport type(t);
    type->auto_fill_type_object(FLOCKMAP_TYPE_OBJECTS != 0);  // as the bus does
    type.register_type(p);
    Topic* topic = p->create_topic(name, type.get_type_name(), TOPIC_QOS_DEFAULT);
    w[name] = pub->create_datawriter(topic, q);
    if (w[name] == nullptr) {
      std::fprintf(stderr, "chaos_publisher: no writer for %s\n", name);
      std::exit(1);
    }
  };
  using namespace flockmap::dds;
  make(kPoseTopic, new wire::PosePubSubType());
  make(kTrackTopic, new wire::PoseTrackPubSubType());
  make(kConsensusTopic, new wire::IteratePubSubType());
  make(kLeaderTopic, new wire::LeaderCommandPubSubType());
  make(kRoleTopic, new wire::RoleAnnouncementPubSubType());
  make(kLeaderStateTopic, new wire::LeaderStatePubSubType());
  make(kMeasurementTopic, new wire::MeasurementReportPubSubType());
  make(kEstimateTopic, new wire::EstimateReportPubSubType());
  make(kMapTopic, new wire::GlobalMapPubSubType());

  long long sent = 0;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  for (long long k = 0; std::chrono::steady_clock::now() < end; ++k) {
    const int a = static_cast<int>(k % agents);
    const long long step = k % 50;
    {  // poses: unknown agent, NaN, negative and far steps (a new one each time: the rejection
       // log must not grow with them), and a forgery of agent a
      for (auto [agent, s, x] :
           std::vector<std::tuple<int, long long, double>>{{agents + 7, step, 0.0},
                                                           {-1, step, 0.0},
                                                           {a, step, kNaN},
                                                           {a, -3, 0.0},
                                                           {a, 1'000'000'000'000LL + k, 0.0},
                                                           {a, step, 0.0}}) {
        wire::Pose m;
        m.agent(agent);
        m.step(s);
        m.q(vec(x, 1.0));
        m.p(vec(0.0, std::isnan(x) ? kNaN : 0.0));
        w[kPoseTopic]->write(&m);
        ++sent;
      }
    }
    {  // tracks: mismatched lengths, empty, too long, NaN, past the last step, forgery
      for (int variant = 0; variant < 6; ++variant) {
        wire::PoseTrack m;
        m.agent(a);
        m.first_step(variant == 4 ? 1'000'000'000'000LL : step);
        const std::size_t n = variant == 1 ? 0 : variant == 2 ? 1000 : 3;
        m.x(std::vector<double>(n, variant == 3 ? kNaN : 0.0));
        m.y(std::vector<double>(n, 1.0));
        m.vx(std::vector<double>(variant == 0 ? 1 : n, 0.0));
        m.vy(std::vector<double>(n, 0.0));
        m.informed(std::vector<bool>(n, false));
        w[kTrackTopic]->write(&m);
        ++sent;
      }
    }
    {  // iterates: mismatched lengths, cell out of range, unsorted, NaN, bad round, forgery
      for (int variant = 0; variant < 6; ++variant) {
        wire::Iterate m;
        m.agent(a);
        m.step(step);
        m.round(variant == 4 ? 10'000 : 0);
        m.degree(variant == 5 ? -2 : 1);
        m.sensing_range(1.6);
        m.cells({1, 2, 3});
        m.x({1.0, 2.0, 3.0});
        m.y({1.0, 1.0, 1.0});
        m.variance({0.1, 0.1, 0.1});
        if (variant == 0) m.x({1.0});
        if (variant == 1) m.cells({1, 2, cells + 5});
        if (variant == 2) m.cells({3, 2, 1});
        if (variant == 3) m.y({1.0, kNaN, 1.0});
        w[kConsensusTopic]->write(&m);
        ++sent;
      }
    }
    {  // leader commands: NaN, unknown recipient, and a forged command to every agent
      wire::LeaderCommand m;
      m.recipient(a);
      m.step(step);
      m.q(vec(kNaN, 0.0));
      m.p(vec(0.0, 0.0));
      w[kLeaderTopic]->write(&m);
      m.recipient(agents + 3);
      m.q(vec(0.0, 0.0));
      w[kLeaderTopic]->write(&m);
      m.recipient(a);
      w[kLeaderTopic]->write(&m);
      sent += 3;
    }
    {  // role announcements: unknown agent, far step, forgery at the selection step
      wire::RoleAnnouncement m;
      m.agent(agents + 1);
      m.step(0);
      w[kRoleTopic]->write(&m);
      m.agent(a);
      m.step(-7);
      w[kRoleTopic]->write(&m);
      m.step(0);
      w[kRoleTopic]->write(&m);
      sent += 3;
    }
    {  // leader state: NaN progress, unsorted informed, forgery
      wire::LeaderState m;
      m.step(step);
      m.q(vec(0.0, 0.0));
      m.p(vec(0.0, 0.0));
      m.progress(kNaN);
      w[kLeaderStateTopic]->write(&m);
      m.progress(0.5);
      m.informed({3, 1});
      w[kLeaderStateTopic]->write(&m);
      m.informed({0, 1});
      w[kLeaderStateTopic]->write(&m);
      sent += 3;
    }
    {  // measurements and estimates: mismatched, zero variance, bad cells, forgery
      wire::MeasurementReport m;
      m.agent(a);
      m.step(step);
      m.cells({0, 1});
      m.value({1.0});
      m.variance({0.1, 0.1});
      w[kMeasurementTopic]->write(&m);
      m.value({1.0, 2.0});
      m.variance({0.0, 0.1});
      w[kMeasurementTopic]->write(&m);
      m.variance({0.1, 0.1});
      w[kMeasurementTopic]->write(&m);
      wire::EstimateReport e;
      e.agent(a);
      e.step(step);
      e.cells({-1, 2});
      e.estimate({1.0, 2.0});
      e.confidence({1.0, 1.0});
      w[kEstimateTopic]->write(&e);
      e.cells({1, 2});
      e.confidence({1.0, -1.0});
      w[kEstimateTopic]->write(&e);
      e.confidence({1.0, 1.0});
      w[kEstimateTopic]->write(&e);
      wire::GlobalMap g;
      g.nx(-4);
      g.estimate({kNaN});
      w[kMapTopic]->write(&g);
      sent += 7;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::printf("chaos_publisher: sent %lld hostile samples\n", sent);
  flockmap::dds::destroy_participant(p);
  return 0;
}
