// A DdsBus constructed while a peer already publishes on its topics: the readers it creates
// first deliver on DDS threads while the constructor is still creating the rest. It used to
// fill its per-topic counter map there without the bus mutex while those listeners looked
// topics up in it (under the mutex): a data race that ThreadSanitizer reports, and that this
// program makes likely by constructing many buses against a busy peer. Built with
// FLOCKMAP_SANITIZE=thread it fails (TSan's exit code) if the race is back. (Since then the
// listeners only queue what they take, and the bus's own thread applies it: no listener
// touches the counters at all; this keeps any listener from racing the constructor again.)
//
// The peer (a participant of its own in this process, named like no flockmap process) writes
// samples every bus rejects ("wrong sender"): a config that claims to be the leader's (the
// config reader is the first reader an agent's bus creates), and poses, iterates and role
// announcements that claim to be agent 1's. Rejected samples take the path that looks topics
// up (DdsBus::note_rejected).
//
// It constructs buses until OVERLAPS of them had rejected samples at their first receive()
// after construction (listeners ran while it was creating the rest: each a chance for TSan to
// see a race), and fails if MAX_ROUNDS constructions did not get there.
//
// usage (inside scripts/netns-run): bus_construct_race DOMAIN OVERLAPS MAX_ROUNDS
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <thread>

#include <spdlog/spdlog.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include "flockmap/dds/dds_bus.hpp"
#include "flockmap/dds/participant.hpp"
#include "flockmap/dds/topics.hpp"
#include "flockmapPubSubTypes.h"
#if FLOCKMAP_TYPE_OBJECTS
#include "flockmapTypeObject.h"
#endif

namespace fdds = eprosima::fastdds::dds;
namespace fdd = flockmap::dds;
namespace wire = flockmap::wire;

namespace {

// Writes forged samples on four topics until stopped.
class Peer {
 public:
  explicit Peer(const fdd::DdsOptions& o) {
#if FLOCKMAP_TYPE_OBJECTS
    registerflockmapTypes();
#endif
    participant_ = fdd::create_participant(o, "flockmap-race-peer", nullptr);
    publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    if (publisher_ == nullptr) throw std::runtime_error("no publisher");
    // The leader's config is read in the leader's partition only; a forger picks it too.
    fdds::PublisherQos leaders = fdds::PUBLISHER_QOS_DEFAULT;
    leaders.partition().push_back(fdd::participant_name(fdd::Role::leader).c_str());
    config_publisher_ = participant_->create_publisher(leaders);
    if (config_publisher_ == nullptr) throw std::runtime_error("no publisher");
    config_ = writer(fdd::kConfigTopic, new wire::ProcessConfigPubSubType(), config_publisher_);
    pose_ = writer(fdd::kPoseTopic, new wire::PosePubSubType());
    iterate_ = writer(fdd::kConsensusTopic, new wire::IteratePubSubType());
    role_ = writer(fdd::kRoleTopic, new wire::RoleAnnouncementPubSubType());
    thread_ = std::thread([this] { run(); });
  }
  ~Peer() {
    stop_ = true;
    thread_.join();
    fdd::destroy_participant(participant_);
  }
  Peer(const Peer&) = delete;
  Peer& operator=(const Peer&) = delete;
  long long written() const { return written_; }

 private:
  fdds::DataWriter* writer(const char* topic, fdds::TopicDataType* type,
                           fdds::Publisher* publisher = nullptr) {
    if (publisher == nullptr) publisher = publisher_;
    fdds::TypeSupport t(type);
    t->auto_fill_type_object(FLOCKMAP_TYPE_OBJECTS != 0);  // as the bus does
    t.register_type(participant_);
    fdds::Topic* tp = participant_->create_topic(topic, t.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    fdds::DataWriterQos q = fdds::DATAWRITER_QOS_DEFAULT;
    q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    q.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
    q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    q.history().depth = 4;
    fdds::DataWriter* w = tp == nullptr ? nullptr : publisher->create_datawriter(tp, q);
    if (w == nullptr) throw std::runtime_error(std::string("no writer for ") + topic);
    return w;
  }

  void run() {
    wire::ProcessConfig config;
    config.name(fdd::participant_name(fdd::Role::leader));  // not who sends it
    config.version(wire::PROTOCOL_VERSION);
    config.scenario("forged: {}");
    wire::Pose pose;
    pose.agent(1);  // not who sends it either
    wire::Iterate iterate;
    iterate.agent(1);
    iterate.degree(1);
    iterate.sensing_range(1.0);
    wire::RoleAnnouncement role;
    role.agent(1);
    for (long long k = 0; !stop_; ++k) {
      pose.step(k % 50);
      iterate.step(k % 50);
      role.step(k % 50);
      config_->write(&config);
      pose_->write(&pose);
      iterate_->write(&iterate);
      role_->write(&role);
      written_ += 4;
      // Busy, but leaves the constructing thread a core on a 2-core machine.
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  }

  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Publisher* config_publisher_ = nullptr;
  fdds::DataWriter* config_ = nullptr;
  fdds::DataWriter* pose_ = nullptr;
  fdds::DataWriter* iterate_ = nullptr;
  fdds::DataWriter* role_ = nullptr;
  std::atomic<bool> stop_{false};
  std::atomic<long long> written_{0};
  std::thread thread_;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: bus_construct_race DOMAIN OVERLAPS MAX_ROUNDS\n");
    return 2;
  }
  spdlog::set_level(spdlog::level::err);  // every rejection is logged as a warning
  fdd::DdsOptions o;
  o.domain = std::atoi(argv[1]);
  const int wanted = std::atoi(argv[2]);
  const int max_rounds = std::atoi(argv[3]);
  fdd::Limits limits;
  limits.agents = 7;
  limits.cells = 483;
  limits.rounds = 10;
  limits.steps = 100;
  limits.track_every = 10;

  // The peer announces itself four times a second (a quarter of its lease): a bus that missed
  // its first announcement discovers it while still being constructed (with the default 1 s,
  // measured: in about 1 of 3 constructions only after the constructor had returned).
  fdd::DdsOptions peer_options = o;
  peer_options.lease_seconds = 1.0;
  Peer peer(peer_options);
  int rounds = 0;
  int overlaps = 0;  // constructions whose listeners had rejected samples when it returned
  std::uint64_t early_samples = 0;
  const auto t0 = std::chrono::steady_clock::now();
  while (overlaps < wanted && rounds < max_rounds) {
    ++rounds;
    fdd::DdsBus bus(o, fdd::Role::agent, 0, limits);
    std::uint64_t rejected = 0;
    bus.receive();  // what the listeners queued, most of it while the constructor ran
    for (const auto& [topic, c] : bus.counters()) rejected += c.rejected;
    overlaps += rejected > 0 ? 1 : 0;
    early_samples += rejected;
    // Let the listeners run on for a moment with the bus complete, as a process would.
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf(
      "%d constructions in %.1f s; in %d of them listeners had rejected samples by the time the "
      "constructor returned (%llu samples); the peer wrote %lld\n",
      rounds, seconds, overlaps, static_cast<unsigned long long>(early_samples), peer.written());
  return overlaps >= wanted ? 0 : 1;
}
