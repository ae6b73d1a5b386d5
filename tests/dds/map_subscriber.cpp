// An external tool's view of the map: written only against idl/flockmap.idl and the QoS the
// README documents for flockmap/map (RELIABLE, TRANSIENT_LOCAL, KEEP_LAST 1), with its own
// localhost-only participant set-up (none of flockmap's DDS code).
//
// usage: map_subscriber DOMAIN TIMEOUT_SECONDS MIN_STEP [SECURE_DIR]
// With SECURE_DIR (a set of scripts/make-certs.sh) it joins a secure swarm as the tool it has
// a certificate for (flockmap-tool): the DDS Security properties a tool sets, and a
// subscriber in every partition (a secure swarm's writers are in their process's partition).
// Prints "map step=S steps=T nx=X ny=Y known=K coverage=C" for the first map whose step is at
// least MIN_STEP and exits 0; exits 1 if none came within the timeout, 2 on bad arguments.
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <string>

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/subscriber/qos/SubscriberQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include "flockmapPubSubTypes.h"

using namespace eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::IPLocator;
using eprosima::fastrtps::rtps::Locator_t;

namespace {

struct Listener : DataReaderListener {
  std::mutex m;
  std::condition_variable cv;
  long long min_step = 0;
  bool got = false;
  flockmap::wire::GlobalMap map;
  void on_data_available(DataReader* reader) override {
    flockmap::wire::GlobalMap sample;
    SampleInfo info;
    while (reader->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      std::lock_guard<std::mutex> lock(m);
      if (!got && sample.step() >= min_step) {
        map = sample;
        got = true;
        cv.notify_all();
      }
    }
  }
};

Locator_t local(uint32_t port) {
  Locator_t l;
  IPLocator::setIPv4(l, "127.0.0.1");
  l.port = port;
  return l;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4 && argc != 5) {
    std::fprintf(stderr, "usage: map_subscriber DOMAIN TIMEOUT_SECONDS MIN_STEP [SECURE_DIR]\n");
    return 2;
  }
  const int domain = std::atoi(argv[1]);
  const double timeout = std::atof(argv[2]);
  Listener listener;
  listener.min_step = std::atoll(argv[3]);

  DomainParticipantQos pq;
  pq.name("map-subscriber-test-tool");
  pq.transport().use_builtin_transports = false;
  const std::string secure = argc == 5 ? argv[4] : "";
  if (secure.empty()) {
    pq.transport().user_transports.push_back(
        std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>());
  } else {
    const std::string dir = "file://" + secure + "/";
    auto& props = pq.properties().properties();
    props.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
    props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", dir + "identity_ca.pem");
    props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate",
                       dir + "flockmap-tool.cert.pem");
    props.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", dir + "flockmap-tool.key.pem");
    props.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
    props.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca",
                       dir + "permissions_ca.pem");
    props.emplace_back("dds.sec.access.builtin.Access-Permissions.governance",
                       dir + "governance.p7s");
    props.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions",
                       dir + "flockmap-tool.permissions.p7s");
    props.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
  }
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList.emplace_back("127.0.0.1");
  udp->maxInitialPeersRange = 64;
  pq.transport().user_transports.push_back(udp);
  pq.wire_protocol().builtin.metatrafficUnicastLocatorList.push_back(local(0));
  pq.wire_protocol().builtin.initialPeersList.push_back(local(0));
  DomainParticipant* p = DomainParticipantFactory::get_instance()->create_participant(domain, pq);
  if (p == nullptr) {
    std::fprintf(stderr, "map_subscriber: could not create the participant\n");
    return 1;
  }
  TypeSupport type(new flockmap::wire::GlobalMapPubSubType());
  type.register_type(p);
  Topic* topic = p->create_topic("flockmap/map", type.get_type_name(), TOPIC_QOS_DEFAULT);
  SubscriberQos sq = SUBSCRIBER_QOS_DEFAULT;
  if (!secure.empty()) sq.partition().push_back("*");
  Subscriber* sub = p->create_subscriber(sq);
  DataReaderQos rq = DATAREADER_QOS_DEFAULT;
  rq.reliability().kind = RELIABLE_RELIABILITY_QOS;
  rq.durability().kind = TRANSIENT_LOCAL_DURABILITY_QOS;
  rq.history().kind = KEEP_LAST_HISTORY_QOS;
  rq.history().depth = 1;
  rq.endpoint().history_memory_policy =
      eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  DataReader* reader =
      topic && sub ? sub->create_datareader(topic, rq, &listener, StatusMask::data_available())
                   : nullptr;
  int rc = 1;
  if (reader != nullptr) {
    std::unique_lock<std::mutex> lock(listener.m);
    if (listener.cv.wait_for(lock, std::chrono::duration<double>(timeout),
                             [&] { return listener.got; })) {
      const auto& m = listener.map;
      std::size_t known = 0;
      for (double v : m.estimate()) known += std::isnan(v) ? 0 : 1;
      const bool sane = m.version() == flockmap::wire::PROTOCOL_VERSION && m.nx() > 0 &&
                        m.ny() > 0 &&
                        m.estimate().size() == static_cast<std::size_t>(m.nx()) * m.ny() &&
                        m.confidence().size() == m.estimate().size();
      std::printf("map step=%lld steps=%lld nx=%d ny=%d known=%zu coverage=%.6f sane=%d\n",
                  static_cast<long long>(m.step()), static_cast<long long>(m.steps()), m.nx(),
                  m.ny(), known, m.coverage(), sane ? 1 : 0);
      rc = sane ? 0 : 1;
    } else {
      std::fprintf(stderr, "map_subscriber: no map with step >= %lld within %.1f s\n",
                   listener.min_step, timeout);
    }
  }
  p->delete_contained_entities();
  DomainParticipantFactory::get_instance()->delete_participant(p);
  return rc;
}
