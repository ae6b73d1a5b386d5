// floor: the cost of a bare lock-step all-to-all exchange over Fast DDS, with no algorithm,
// the floor under what flockmap's processes pay per round (bench/floor/README.md).
//
// One process of N. Every round it publishes one sample of a given size, then waits until it
// holds that round's sample from each of the other N-1 processes, then goes to the next round.
// Participant and QoS are set up the way flockmap's localhost profile and bus do it, but from
// scratch: this file shares no code, header or IDL with flockmap.
//
// usage: floor --id I --processes N [--rounds R] [--warmup W] [--bytes B] [--domain D]
//              [--shm-segment BYTES] [--lease S] [--udp-data 0|1]
// Prints one line: "floor id=I processes=N bytes=B rounds=R median_ms=... mean_ms=...
// p90_ms=... max_ms=... cpu_s=... wall_s=... stalls=K"; exit status 0, 1 if the exchange
// could not complete (a peer never came or stopped sending), 2 for bad arguments.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <numeric>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "floorPubSubTypes.h"

namespace fdds = eprosima::fastdds::dds;
namespace frtps = eprosima::fastrtps::rtps;
using Clock = std::chrono::steady_clock;

namespace {

struct Options {
  int id = -1;
  int processes = 0;
  int rounds = 200;
  int warmup = 20;
  int bytes = 1200;
  int domain = 0;
  std::uint32_t shm_segment = 2'000'000;  // what flockmap picks for up to ~60 agents
  double lease = 4.0;
  bool udp_data = false;           // see participant_qos()
  double stall_seconds = 5.0;      // a round this long counts as a stall (and is reported)
  double give_up_seconds = 120.0;  // a round this long ends the run with status 1
};

bool parse(int argc, char** argv, Options& o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) return false;
    const char* v = argv[++i];
    char* end = nullptr;
    const double x = std::strtod(v, &end);
    if (end == v || *end != '\0') return false;
    if (a == "--id")
      o.id = static_cast<int>(x);
    else if (a == "--processes")
      o.processes = static_cast<int>(x);
    else if (a == "--rounds")
      o.rounds = static_cast<int>(x);
    else if (a == "--warmup")
      o.warmup = static_cast<int>(x);
    else if (a == "--bytes")
      o.bytes = static_cast<int>(x);
    else if (a == "--domain")
      o.domain = static_cast<int>(x);
    else if (a == "--shm-segment")
      o.shm_segment = static_cast<std::uint32_t>(x);
    else if (a == "--lease")
      o.lease = x;
    else if (a == "--udp-data")
      o.udp_data = x != 0.0;
    else
      return false;
  }
  return o.processes >= 1 && o.id >= 0 && o.id < o.processes && o.rounds >= 1 && o.warmup >= 0 &&
         o.bytes >= 0 && o.domain >= 0 && o.domain <= 232 && o.lease >= 0.5;
}

frtps::Locator_t udp_locator(const char* address, std::uint32_t port) {
  frtps::Locator_t l;
  l.kind = LOCATOR_KIND_UDPv4;
  frtps::IPLocator::setIPv4(l, address);
  l.port = port;
  return l;
}

eprosima::fastrtps::Duration_t seconds(double s) {
  const auto whole = static_cast<std::int32_t>(s);
  return eprosima::fastrtps::Duration_t(whole, static_cast<std::uint32_t>((s - whole) * 1e9));
}

// Localhost only: no builtin transports; shared memory plus UDPv4 whitelisted to 127.0.0.1;
// a metatraffic unicast locator on 127.0.0.1 (which turns multicast discovery off) and
// initial peers on 127.0.0.1 probing the port range of every local participant.
fdds::DomainParticipantQos participant_qos(const Options& o) {
  fdds::DomainParticipantQos qos;
  qos.name("floor-" + std::to_string(o.id));
  qos.transport().use_builtin_transports = false;
  auto shm = std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>();
  shm->segment_size(o.shm_segment);
  qos.transport().user_transports.push_back(shm);
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList.emplace_back("127.0.0.1");
  udp->maxInitialPeersRange = static_cast<std::uint32_t>(std::max(4, o.processes + 4));
  qos.transport().user_transports.push_back(udp);
  auto& builtin = qos.wire_protocol().builtin;
  builtin.discovery_config.leaseDuration = seconds(o.lease);
  builtin.discovery_config.leaseDuration_announcementperiod = seconds(o.lease / 4.0);
  builtin.discovery_config.initial_announcements.count = 5;
  builtin.metatrafficMulticastLocatorList.clear();
  builtin.metatrafficUnicastLocatorList.clear();
  builtin.initialPeersList.clear();
  builtin.metatrafficUnicastLocatorList.push_back(udp_locator("127.0.0.1", 0));
  builtin.initialPeersList.push_back(udp_locator("127.0.0.1", 0));
  // Like flockmap's localhost profile, no default unicast locator of our own: every transport
  // announces its own (UDP 127.0.0.1 only, by the whitelist), and processes of this computer
  // exchange samples over shared memory. --udp-data 1 sets one on UDP 127.0.0.1, as flockmap
  // did before 2026-12-14: Fast DDS then announces only it, so samples go over UDP loopback
  // and shared memory carries nothing.
  if (o.udp_data) {
    qos.wire_protocol().default_unicast_locator_list.push_back(udp_locator("127.0.0.1", 0));
  }
  return qos;
}

constexpr int kDepth = 8;  // a peer is at most one round ahead; room to spare

fdds::DataWriterQos writer_qos(const Options& o) {
  fdds::DataWriterQos q = fdds::DATAWRITER_QOS_DEFAULT;
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.reliability().max_blocking_time = seconds(1.0);
  q.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = kDepth;
  q.resource_limits().max_instances = 1;  // this process's own key
  q.resource_limits().max_samples_per_instance = kDepth;
  q.resource_limits().max_samples = kDepth;
  q.resource_limits().allocated_samples = kDepth;
  q.endpoint().history_memory_policy = frtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  q.reliable_writer_qos().times.heartbeatPeriod = seconds(0.020);
  q.reliable_writer_qos().times.nackResponseDelay = seconds(0.0);
  q.writer_resource_limits().matched_subscriber_allocation =
      eprosima::fastrtps::ResourceLimitedContainerConfig(
          0, static_cast<std::size_t>(o.processes) + 16, 1);
  return q;
}

fdds::DataReaderQos reader_qos(const Options& o) {
  const int instances = 2 * o.processes + 32;  // one per process, with room (default is 10)
  fdds::DataReaderQos q = fdds::DATAREADER_QOS_DEFAULT;
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = kDepth;
  q.resource_limits().max_instances = instances;
  q.resource_limits().max_samples_per_instance = kDepth;
  q.resource_limits().max_samples = instances * kDepth;
  q.resource_limits().allocated_samples = std::min(instances * kDepth, 64);
  q.endpoint().history_memory_policy = frtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  q.reliable_reader_qos().times.heartbeatResponseDelay = seconds(0.0);
  return q;
}

// What the DDS threads hand to the main loop: samples by (round, sender), matches.
struct Inbox {
  std::mutex mutex;
  std::condition_variable changed;
  std::map<std::pair<long long, int>, std::vector<double>> samples;
  std::map<long long, int> count;  // samples held per round
  int matched_writers = 0;
  int matched_readers = 0;
};

class ReaderListener final : public fdds::DataReaderListener {
 public:
  ReaderListener(Inbox& inbox, int self) : inbox_(inbox), self_(self) {}

  void on_data_available(fdds::DataReader* reader) override {
    floorbench::Sample s;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data || s.id() == self_) continue;  // our own comes back too
      std::lock_guard<std::mutex> held(inbox_.mutex);
      if (inbox_.samples.emplace(std::make_pair(s.round(), s.id()), std::move(s.payload()))
              .second) {
        ++inbox_.count[s.round()];
      }
      inbox_.changed.notify_all();
    }
  }

  void on_subscription_matched(fdds::DataReader* /*r*/,
                               const fdds::SubscriptionMatchedStatus& st) override {
    std::lock_guard<std::mutex> held(inbox_.mutex);
    inbox_.matched_writers = st.current_count;
    inbox_.changed.notify_all();
  }

 private:
  Inbox& inbox_;
  int self_;
};

class WriterListener final : public fdds::DataWriterListener {
 public:
  explicit WriterListener(Inbox& inbox) : inbox_(inbox) {}
  void on_publication_matched(fdds::DataWriter* /*w*/,
                              const fdds::PublicationMatchedStatus& st) override {
    std::lock_guard<std::mutex> held(inbox_.mutex);
    inbox_.matched_readers = st.current_count;
    inbox_.changed.notify_all();
  }

 private:
  Inbox& inbox_;
};

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(pos);
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

int run(const Options& o) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipant* participant =
      factory->create_participant(static_cast<fdds::DomainId_t>(o.domain), participant_qos(o));
  if (participant == nullptr) {
    std::fprintf(stderr, "floor %d: could not create the participant\n", o.id);
    return 1;
  }
  Inbox inbox;
  ReaderListener reader_listener(inbox, o.id);
  WriterListener writer_listener(inbox);
  int status = 0;
  auto fail = [&](const char* what) {
    std::fprintf(stderr, "floor %d: %s\n", o.id, what);
    status = 1;
  };

  fdds::TypeSupport type(new floorbench::SamplePubSubType());
  fdds::Topic* topic = nullptr;
  fdds::Publisher* publisher = participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  fdds::Subscriber* subscriber = participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  fdds::DataWriter* writer = nullptr;
  fdds::DataReader* reader = nullptr;
  if (type.register_type(participant) == ReturnCode_t::RETCODE_OK) {
    topic =
        participant->create_topic("floor/sample", type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  }
  if (topic != nullptr && publisher != nullptr && subscriber != nullptr) {
    writer = publisher->create_datawriter(topic, writer_qos(o), &writer_listener,
                                          fdds::StatusMask::publication_matched());
    reader = subscriber->create_datareader(topic, reader_qos(o), &reader_listener,
                                           fdds::StatusMask::data_available()
                                               << fdds::StatusMask::subscription_matched());
  }
  if (writer == nullptr || reader == nullptr) fail("could not create the topic, writer or reader");

  // Start: every process's writer and reader matched (our own included).
  if (status == 0) {
    std::unique_lock<std::mutex> held(inbox.mutex);
    const bool all = inbox.changed.wait_for(held, std::chrono::seconds(120), [&] {
      return inbox.matched_writers >= o.processes && inbox.matched_readers >= o.processes;
    });
    if (!all) fail("not every peer was discovered within 120 s");
  }

  floorbench::Sample out;
  out.id(o.id);
  const int doubles = std::max(0, (o.bytes - 28 + 4) / 8);  // 28 bytes of header and key
  out.payload().assign(static_cast<std::size_t>(doubles), 0.5);
  const std::size_t wire_bytes = floorbench::Sample::getCdrSerializedSize(out) + 4;

  std::vector<double> round_ms;
  round_ms.reserve(static_cast<std::size_t>(o.rounds));
  // One round: write ours, wait for everyone else's, read them, forget them. Returns false
  // (status 1) if a peer stopped sending.
  int stalls = 0;
  const auto exchange = [&](int r) {
    const auto t0 = Clock::now();
    out.round(r);
    out.payload()[0] = static_cast<double>(r);  // contents change every round, as real data do
    if (!writer->write(&out)) {
      fail("write failed");
      return false;
    }
    std::unique_lock<std::mutex> held(inbox.mutex);
    const auto have_all = [&] { return inbox.count[r] >= o.processes - 1; };
    bool stalled = false;
    while (!have_all()) {
      if (!inbox.changed.wait_for(held, std::chrono::duration<double>(o.stall_seconds), have_all)) {
        stalled = true;
        if (Clock::now() - t0 > std::chrono::duration<double>(o.give_up_seconds)) {
          fail("a round took longer than the give-up time: a peer stopped sending");
          return false;
        }
      }
    }
    stalls += stalled ? 1 : 0;
    double sum = 0.0;
    for (int j = 0; j < o.processes; ++j) {
      const auto it = inbox.samples.find({r, j});
      if (it != inbox.samples.end() && !it->second.empty()) sum += it->second.front();
    }
    (void)sum;
    inbox.samples.erase(inbox.samples.begin(), inbox.samples.lower_bound({r + 1, -1}));
    inbox.count.erase(r);
    return true;
  };

  double cpu_start = 0.0;
  auto timed_start = Clock::now();
  const int total = o.warmup + o.rounds;
  for (int r = 0; status == 0 && r < total; ++r) {
    if (r == o.warmup) {
      cpu_start = cpu_seconds();
      timed_start = Clock::now();
    }
    const auto t0 = Clock::now();
    if (!exchange(r)) break;
    if (r >= o.warmup) {
      round_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    }
  }
  const double wall = std::chrono::duration<double>(Clock::now() - timed_start).count();
  const double cpu = cpu_seconds() - cpu_start;

  // Figures first: what follows (peers leaving) has been seen to trip an assertion inside
  // Fast DDS 2.9.1 (PDP.cpp:1140, check_remote_participant_liveliness) under heavy load.
  if (status == 0) {
    const double mean = std::accumulate(round_ms.begin(), round_ms.end(), 0.0) /
                        static_cast<double>(round_ms.size());
    std::printf(
        "floor id=%d processes=%d bytes=%zu rounds=%d median_ms=%.4f mean_ms=%.4f "
        "p90_ms=%.4f max_ms=%.4f cpu_s=%.4f wall_s=%.4f stalls=%d\n",
        o.id, o.processes, wire_bytes, o.rounds, quantile(round_ms, 0.5), mean,
        quantile(round_ms, 0.9), quantile(round_ms, 1.0), cpu, wall, stalls);
    std::fflush(stdout);
  }
  // Leaving has been seen to deadlock inside Fast DDS 2.9.1 with 50 processes (the event
  // thread in PDP::check_remote_participant_liveliness waiting for the PDP mutex, the main
  // thread in ~TimedEvent waiting for the event thread): the figures are out, so a teardown
  // that takes longer than this ends the process anyway.
  std::thread([status] {
    std::this_thread::sleep_for(std::chrono::seconds(60));
    std::fprintf(stderr, "floor: leaving the domain hung for 60 s (inside Fast DDS); exiting\n");
    std::_Exit(status);
  }).detach();
  // A last, untimed round as a barrier: nobody leaves while a peer still waits for a timed
  // sample.
  if (status == 0) exchange(total);
  // Our last sample must reach everyone before we leave (they may still wait for it).
  if (writer != nullptr) writer->wait_for_acknowledgments(seconds(10.0));
  participant->delete_contained_entities();
  factory->delete_participant(participant);
  return status;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (!parse(argc, argv, o)) {
    std::fprintf(stderr,
                 "usage: floor --id I --processes N [--rounds R] [--warmup W] [--bytes B] "
                 "[--domain D] [--shm-segment BYTES] [--lease S] [--udp-data 0|1]\n");
    return 2;
  }
  return run(o);
}
