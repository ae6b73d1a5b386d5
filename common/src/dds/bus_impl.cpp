#include "bus_impl.hpp"

#include <algorithm>
#include <chrono>
#include <mutex>
#include <sstream>
#include <thread>

#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/publisher/qos/PublisherQos.hpp>
#include <fastdds/dds/subscriber/qos/SubscriberQos.hpp>
#include <fastdds/rtps/builtin/data/WriterProxyData.h>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "flockmap/dds/participant.hpp"
#include "flockmapPubSubTypes.h"
#if FLOCKMAP_TYPE_OBJECTS
#include "flockmapTypeObject.h"
#endif
#include "guarded.hpp"
#include "recipient_filter.hpp"

namespace flockmap::dds {

namespace detail {
thread_local std::string refused_payload;  // guarded.hpp

// The agent id in a participant name "flockmap-agent-K", or -1.
core::AgentId agent_of(const std::string& name) {
  static const std::string prefix = "flockmap-agent-";
  if (name.compare(0, prefix.size(), prefix) != 0) return -1;
  const std::string digits = name.substr(prefix.size());
  if (digits.empty() || digits.size() > 9 ||
      digits.find_first_not_of("0123456789") != std::string::npos) {
    return -1;
  }
  return static_cast<core::AgentId>(std::stol(digits));
}

Sender sender_of_partitions(const std::vector<std::string>& partitions) {
  Sender found;
  int roles = 0;
  for (const std::string& p : partitions) {
    const core::AgentId agent = agent_of(p);
    if (agent >= 0 || p == "flockmap-leader" || p == "flockmap-monitor") {
      found = Sender{p, agent};
      ++roles;
    }
  }
  return roles == 1 ? found : Sender{};
}

fdds::DataWriterQos writer_qos(const QosPlan& plan, int agents, double heartbeat_seconds) {
  fdds::DataWriterQos q = fdds::DATAWRITER_QOS_DEFAULT;
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(1, 0);
  q.durability().kind =
      plan.transient_local ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = plan.depth;
  q.resource_limits().max_instances = plan.writer_instances;
  q.resource_limits().max_samples_per_instance = plan.depth;
  // One depth more than the instances can hold: Fast DDS checks "history full" (and then
  // blocks up to max_blocking_time for acknowledgements, and fails) before KEEP_LAST gets to
  // replace an instance's oldest sample. With the headroom it never blocks.
  q.resource_limits().max_samples = (plan.writer_instances + 1) * plan.depth;
  q.resource_limits().allocated_samples = std::min(q.resource_limits().max_samples, 64);
  q.endpoint().history_memory_policy = frtps::DYNAMIC_REUSABLE_MEMORY_MODE;
  // A lost fragment must not stall a lock-step round for the default 3 s (DdsOptions).
  q.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(heartbeat_seconds);
  q.reliable_writer_qos().times.nackResponseDelay = eprosima::fastrtps::Duration_t(0, 0);
  if (plan.asserted) {
    q.liveliness().kind = fdds::MANUAL_BY_TOPIC_LIVELINESS_QOS;
    q.liveliness().lease_duration = eprosima::fastrtps::Duration_t(kRunningLease);
  }
  q.writer_resource_limits().reader_filters_allocation =
      eprosima::fastrtps::ResourceLimitedContainerConfig(0, static_cast<std::size_t>(agents) + 8,
                                                         1);
  q.writer_resource_limits().matched_subscriber_allocation =
      eprosima::fastrtps::ResourceLimitedContainerConfig(0, static_cast<std::size_t>(agents) + 16,
                                                         1);
  return q;
}

std::string take_refusal() { return std::exchange(refused_payload, std::string()); }

fdds::DataReaderQos reader_qos(const QosPlan& plan, std::size_t largest) {
  fdds::DataReaderQos q = fdds::DATAREADER_QOS_DEFAULT;
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind =
      plan.transient_local ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = plan.depth;
  q.resource_limits().max_instances = plan.reader_instances;
  q.resource_limits().max_samples_per_instance = plan.depth;
  q.resource_limits().max_samples = (plan.reader_instances + 1) * plan.depth;
  // A fixed pool of payloads of the largest genuine sample (the type's size, Guarded): a
  // longer one is dropped by Fast DDS before it takes any memory. With payloads that grew on
  // demand, a flood of oversized samples left each reader's pool holding its depth of them
  // (agent 0: +3.6 MB in 20 s). Only what a few MB hold is allocated up front; the pool grows
  // to max_samples as needed. A topic whose largest sample is huge (the scenario text) keeps
  // payloads that grow, and the length check alone.
  constexpr std::size_t kFixedPoolUpTo = 1 << 18;
  constexpr std::size_t kUpFront = 4 << 20;
  const auto up_front = static_cast<std::int32_t>(std::max<std::size_t>(1, kUpFront / largest));
  q.resource_limits().allocated_samples =
      std::min({q.resource_limits().max_samples, 64, up_front});
  q.endpoint().history_memory_policy = largest <= kFixedPoolUpTo
                                           ? frtps::PREALLOCATED_MEMORY_MODE
                                           : frtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  q.reliable_reader_qos().times.heartbeatResponseDelay = eprosima::fastrtps::Duration_t(0, 0);
  if (plan.asserted) {
    q.liveliness().kind = fdds::MANUAL_BY_TOPIC_LIVELINESS_QOS;
    q.liveliness().lease_duration = eprosima::fastrtps::Duration_t(kRunningLease);
  }
  return q;
}

}  // namespace detail

namespace {

std::string prefix_text(const frtps::GuidPrefix_t& p) {
  std::ostringstream o;
  o << p;
  return o.str();
}

const char* describe_status(frtps::ParticipantDiscoveryInfo::DISCOVERY_STATUS s) {
  using S = frtps::ParticipantDiscoveryInfo::DISCOVERY_STATUS;
  switch (s) {
    case S::DISCOVERED_PARTICIPANT: return "discovered";
    case S::CHANGED_QOS_PARTICIPANT: return "changed its QoS";
    case S::REMOVED_PARTICIPANT: return "removed";
    case S::DROPPED_PARTICIPANT: return "dropped (lease expired)";
  }
  return "?";
}

}  // namespace

DdsBus::Impl::Impl(DdsBus& bus, const DdsOptions& options)
    : bus_(bus), participant_listener_(*this), heartbeat_seconds_(options.heartbeat_seconds) {
#if FLOCKMAP_TYPE_OBJECTS
  registerflockmapTypes();  // type objects, announced in discovery for eProsima's tools
#endif
  own_name_ = participant_name(bus.role_, bus.id_);
  secure_ = !options.secure.empty();
  if (!secure_) {
    spdlog::warn("without --secure anyone on DDS domain {} can speak for anyone: a participant "
                 "name proves nothing (README, \"Secure swarm\")",
                 options.domain);
  }
  participant_ = create_participant(options, own_name_, &participant_listener_);
  if (secure_) {
    spdlog::info("DDS Security on (certificates in {}): this process speaks as {} only",
                 options.secure, own_name_);
  }
  own_prefix_ = participant_->guid().guidPrefix;
  names_.bind_self(own_name_, own_prefix_);
  register_recipient_filter(participant_);  // the agents' readers and the leader's writer
  fdds::PublisherQos pub_qos = fdds::PUBLISHER_QOS_DEFAULT;
  fdds::SubscriberQos sub_qos = fdds::SUBSCRIBER_QOS_DEFAULT;
  if (secure_) {
    // What access control enforces (docs/SECURITY.md): the certificate of NAME may write only
    // in partition NAME, so a reader knows whom a writer speaks for from its partition.
    pub_qos.partition().push_back(own_name_.c_str());
    sub_qos.partition().push_back("*");
  }
  publisher_ = participant_->create_publisher(pub_qos);
  subscriber_ = participant_->create_subscriber(sub_qos);
  if (publisher_ == nullptr || subscriber_ == nullptr) {
    throw std::runtime_error("could not create the DDS publisher or subscriber");
  }
  topic<wire::PosePubSubType>(kPoseTopic);
  topic<wire::PoseTrackPubSubType>(kTrackTopic);
  topic<wire::IteratePubSubType>(kConsensusTopic);
  topic<wire::LeaderCommandPubSubType>(kLeaderTopic);
  topic<wire::RoleAnnouncementPubSubType>(kRoleTopic);
  topic<wire::LeaderStatePubSubType>(kLeaderStateTopic);
  topic<wire::MeasurementReportPubSubType>(kMeasurementTopic);
  topic<wire::EstimateReportPubSubType>(kEstimateTopic);
  topic<wire::GlobalMapPubSubType>(kMapTopic);
  topic<wire::ProcessConfigPubSubType>(kConfigTopic);
}

DdsBus::Impl::~Impl() {
  if (mover_ != nullptr) {
    {
      std::lock_guard<std::mutex> held(mover_->mutex);
      mover_->stop = true;
    }
    mover_->changed.notify_all();
    mover_->thread.join();
  }
  if (participant_ == nullptr) return;  // closed
  // Let what was written reach its readers before the participant goes (the last estimates
  // matter to the monitor), but never wait long for a reader that is gone.
  for (auto& [name, w] : writers_)
    w->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
  destroy_participant(participant_);
}

void DdsBus::Impl::close() {
  destroy_participant(std::exchange(participant_, nullptr));
  writers_.clear();
  readers_.clear();
  topics_.clear();
}

template <class PubSub>
fdds::Topic* DdsBus::Impl::topic(const std::string& name) {
  fdds::TypeSupport type(
      new detail::Guarded<PubSub>(largest_sample_bytes<typename PubSub::type>(bus_.limits_)));
  // Type objects and type information only when built for eProsima's tools (idl/CMakeLists.txt,
  // FLOCKMAP_TYPE_OBJECTS): other vendors refuse Fast DDS 2.9's TYPE_INFORMATION and would
  // never match our endpoints. Endpoints then match by type name.
  type->auto_fill_type_object(FLOCKMAP_TYPE_OBJECTS != 0);
  type->auto_fill_type_information(FLOCKMAP_TYPE_OBJECTS != 0);
  if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("could not register the DDS type of " + name);
  }
  fdds::Topic* t = participant_->create_topic(name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  if (t == nullptr) throw std::runtime_error("could not create the DDS topic " + name);
  topics_[name] = t;
  return t;
}

void DdsBus::Impl::add_writer(const std::string& topic_name, fdds::Publisher* publisher) {
  if (publisher == nullptr) publisher = publisher_;
  fdds::DataWriter* w =
      publisher->create_datawriter(topics_.at(topic_name), writer_qos_of(topic_name));
  if (w == nullptr) throw std::runtime_error("could not create the DDS writer of " + topic_name);
  writers_[topic_name] = w;
}

void DdsBus::Impl::add_pulse_writer(fdds::Publisher* publisher) {
  fdds::DataWriterQos qos = writer_qos_of(kConfigTopic);
  // A reader that asks for no deadline (the default, every vendor's) matches any offered one.
  qos.deadline().period = eprosima::fastrtps::Duration_t(kPulse);
  fdds::DataWriter* w = publisher->create_datawriter(topics_.at(kConfigTopic), qos, &pulse_,
                                                     fdds::StatusMask::offered_deadline_missed());
  if (w == nullptr)
    throw std::runtime_error("could not create the DDS writer of " + std::string(kConfigTopic));
  writers_[kConfigTopic] = w;
}

void DdsBus::Impl::Mover::run() {
  std::unique_lock<std::mutex> held(mutex);
  while (true) {
    changed.wait(held, [this] { return stop || job != nullptr; });
    if (stop) return;
    const std::function<void()> next = std::exchange(job, nullptr);
    held.unlock();
    std::exception_ptr failed;
    try {
      next();
    } catch (...) {
      failed = std::current_exception();
    }
    held.lock();
    error = failed;
    done = true;
    changed.notify_all();
  }
}

bool DdsBus::Impl::bounded(const std::function<void()>& job) {
  if (mover_ == nullptr) {
    mover_ = std::make_unique<Mover>();
    mover_->thread = std::thread([m = mover_.get()] { m->run(); });
  }
  Mover& m = *mover_;
  std::unique_lock<std::mutex> held(m.mutex);
  m.job = job;
  m.done = false;
  m.error = nullptr;
  m.changed.notify_all();
  while (!m.done) {
    if (bus_.wedged()) return false;
    m.changed.wait_for(held, std::chrono::milliseconds(100));
  }
  if (m.error) std::rethrow_exception(std::exchange(m.error, nullptr));
  return true;
}

fdds::Publisher* DdsBus::Impl::own_publisher() {
  if (secure_) return publisher_;
  fdds::PublisherQos q = fdds::PUBLISHER_QOS_DEFAULT;
  q.partition().push_back(own_name_.c_str());
  fdds::Publisher* p = participant_->create_publisher(q);
  if (p == nullptr) throw std::runtime_error("could not create the DDS publisher of " + own_name_);
  return p;
}

fdds::Subscriber* DdsBus::Impl::leader_subscriber() {
  fdds::SubscriberQos q = fdds::SUBSCRIBER_QOS_DEFAULT;
  q.partition().push_back(participant_name(Role::leader).c_str());
  fdds::Subscriber* s = participant_->create_subscriber(q);
  if (s == nullptr) {
    throw std::runtime_error("could not create the DDS subscriber of the leader's partition");
  }
  return s;
}

namespace {
// What a publisher or subscriber of this process is in: `names`, and under --secure the
// partition of its own name first (what access control binds to the certificate).
fdds::PartitionQosPolicy partitions(const std::string* own, const std::vector<std::string>& names) {
  fdds::PartitionQosPolicy p;
  if (own != nullptr) p.push_back(own->c_str());
  for (const std::string& n : names) p.push_back(n.c_str());
  return p;
}
}  // namespace

fdds::Subscriber* DdsBus::Impl::add_tile_endpoints() {
  const std::string* own = secure_ ? &own_name_ : nullptr;
  fdds::PublisherQos tiles = fdds::PUBLISHER_QOS_DEFAULT;
  // No tile yet: a partition no one reads, until the first pose (move_tiles).
  tiles.partition() = partitions(own, {"tile/none"});
  fdds::PublisherQos beacons = fdds::PUBLISHER_QOS_DEFAULT;
  beacons.partition() = partitions(own, {kBeaconPartition});
  fdds::SubscriberQos reads = fdds::SUBSCRIBER_QOS_DEFAULT;
  reads.partition() = partitions(nullptr, {kBeaconPartition});
  tile_publisher_ = participant_->create_publisher(tiles);
  fdds::Publisher* beacon_publisher = participant_->create_publisher(beacons);
  tile_subscriber_ = participant_->create_subscriber(reads);
  if (tile_publisher_ == nullptr || beacon_publisher == nullptr || tile_subscriber_ == nullptr) {
    throw std::runtime_error("could not create the DDS publishers and subscriber of the tiles");
  }
  fdds::DataWriter* w =
      tile_publisher_->create_datawriter(topics_.at(kPoseTopic), writer_qos_of(kPoseTopic));
  fdds::DataWriter* b =
      beacon_publisher->create_datawriter(topics_.at(kPoseTopic), writer_qos_of(kPoseTopic));
  // The iterates in the tiles too: an iterate goes only to neighbours, within r, and a reader
  // is matched with every writer within R - 2h > r (PoseRing), so the consensus writer need
  // not be matched with everyone's reader (each matched reader costs heartbeats,
  // acknowledgements and a GAP per iterate it does not pass).
  fdds::DataWriter* c = tile_publisher_->create_datawriter(topics_.at(kConsensusTopic),
                                                          writer_qos_of(kConsensusTopic));
  if (w == nullptr || b == nullptr || c == nullptr) {
    throw std::runtime_error("could not create the DDS writers of the tiles");
  }
  writers_[kPoseTopic] = w;
  writers_[kPoseBeacon] = b;
  writers_[kConsensusTopic] = c;
  return tile_subscriber_;
}

bool DdsBus::Impl::move_tiles(std::optional<protocol::Tile> tile,
                              std::optional<std::vector<protocol::Tile>> around) {
  return bounded([this, tile = std::move(tile), around = std::move(around)] {
    move_tiles_now(tile, around);
  });
}

void DdsBus::Impl::move_tiles_now(const std::optional<protocol::Tile>& tile,
                                  const std::optional<std::vector<protocol::Tile>>& around) {
  if (tile) {
    fdds::PublisherQos q = tile_publisher_->get_qos();
    q.partition() = partitions(secure_ ? &own_name_ : nullptr, {protocol::partition_of(*tile)});
    if (tile_publisher_->set_qos(q) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("could not move the pose and consensus writers to " +
                               protocol::partition_of(*tile));
    }
  }
  if (around) {
    std::vector<std::string> names{kBeaconPartition};
    for (const protocol::Tile& t : *around) names.push_back(protocol::partition_of(t));
    fdds::SubscriberQos q = tile_subscriber_->get_qos();
    q.partition() = partitions(nullptr, names);
    if (tile_subscriber_->set_qos(q) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("could not move the pose and consensus readers onto " +
                               std::to_string(around->size()) + " tiles");
    }
  }
}

bool DdsBus::Impl::renew_endpoints() {
  return bounded([this] { renew_endpoints_now(); });
}

void DdsBus::Impl::renew_endpoints_now() {
  // How many peers each endpoint had: the new ones are awaited until they have as many (or
  // 3 s passed), since a peer writer keeps only its last few samples for a reader that
  // matches late, and the swarm runs hundreds of steps a second.
  std::vector<int> readers_had, writers_had;
  for (auto& r : readers_) {
    fdds::SubscriptionMatchedStatus st;
    r.reader->get_subscription_matched_status(st);
    readers_had.push_back(st.current_count);
  }
  for (auto& [name, w] : writers_) {
    fdds::PublicationMatchedStatus st;
    w->get_publication_matched_status(st);
    writers_had.push_back(st.current_count);
  }
  for (auto& [name, w] : writers_) {
    const fdds::DataWriterQos qos = w->get_qos();
    fdds::Topic* t = w->get_topic();
    fdds::Publisher* publisher = const_cast<fdds::Publisher*>(w->get_publisher());
    publisher->delete_datawriter(w);
    w = publisher->create_datawriter(t, qos);
    if (w == nullptr) throw std::runtime_error("could not create the DDS writer of " + name + " again");
  }
  for (auto& r : readers_) {
    fdds::Subscriber* subscriber = const_cast<fdds::Subscriber*>(r.reader->get_subscriber());
    subscriber->delete_datareader(r.reader);
    r.reader = subscriber->create_datareader(r.description, r.qos, r.listener, r.mask);
    if (r.reader == nullptr) throw std::runtime_error("could not create a DDS reader again");
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  while (std::chrono::steady_clock::now() < deadline) {
    bool all = true;
    std::size_t i = 0;
    for (auto& r : readers_) {
      fdds::SubscriptionMatchedStatus st;
      r.reader->get_subscription_matched_status(st);
      all = all && st.current_count >= readers_had[i++];
    }
    i = 0;
    for (auto& [name, w] : writers_) {
      fdds::PublicationMatchedStatus st;
      w->get_publication_matched_status(st);
      all = all && st.current_count >= writers_had[i++];
    }
    if (all) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

void DdsBus::Impl::writer_discovered(const frtps::WriterDiscoveryInfo& info) {
  using S = frtps::WriterDiscoveryInfo::DISCOVERY_STATUS;
  const frtps::GUID_t& guid = info.info.guid();
  std::lock_guard<std::mutex> held(writers_mutex_);
  if (info.status == S::REMOVED_WRITER) {
    writer_identity_.erase(guid);
    return;
  }
  writer_identity_[guid] = detail::sender_of_partitions(info.info.m_qos.m_partition.names());
}

void DdsBus::Impl::liveliness_changed(const frtps::GUID_t& writer, int alive_change,
                                      int not_alive_change) {
  const Sender sender = secure_ ? writer_identity(writer) : sender_of(writer.guidPrefix);
  const bool leader = sender.agent < 0 && sender.name == participant_name(Role::leader);
  if (sender.agent < 0 && !leader) return;  // no agent's nor the leader's (a tool's, an impostor's)
  std::ostringstream key;
  key << writer;
  spdlog::debug("the liveliness of {}'s writer {} changed by {:+d} alive, {:+d} not alive",
                sender.name, key.str(), alive_change, not_alive_change);
  bus_.peers_.liveliness_changed(leader ? PeerTracker::kLeader : sender.agent, key.str(),
                                 alive_change, not_alive_change, std::chrono::steady_clock::now());
}

void DdsBus::Impl::on_authentication(const frtps::GuidPrefix_t& prefix, bool ok) {
  spdlog::debug("participant {}: {}", prefix_text(prefix),
                ok ? "authenticated" : "failed its authentication");
  const auto pending = unauthenticated_.find(prefix);
  if (!ok) {
    authenticated_.erase(prefix);
    if (pending != unauthenticated_.end()) unauthenticated_.erase(pending);
    return;
  }
  authenticated_.insert(prefix);
  if (pending != unauthenticated_.end()) {
    const Pending p = std::move(pending->second);
    unauthenticated_.erase(pending);
    on_participant(p.name, prefix, frtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT,
                   p.user_data);
  }
}

void DdsBus::Impl::on_participant(const std::string& name, const frtps::GuidPrefix_t& prefix,
                    frtps::ParticipantDiscoveryInfo::DISCOVERY_STATUS status,
                    const std::vector<std::uint8_t>& user_data) {
  using S = frtps::ParticipantDiscoveryInfo::DISCOVERY_STATUS;
  spdlog::debug("participant {} ({}): {}", name, prefix_text(prefix), describe_status(status));
  if (secure_) {
    if (status == S::DISCOVERED_PARTICIPANT && authenticated_.count(prefix) == 0) {
      // Heard of once it passes; bounded (announcements without a certificate cost nothing
      // to send, each under a new GUID).
      if (unauthenticated_.size() >= 256) unauthenticated_.erase(unauthenticated_.begin());
      unauthenticated_[prefix] = Pending{name, user_data};
      return;
    }
    if (status == S::REMOVED_PARTICIPANT || status == S::DROPPED_PARTICIPANT) {
      authenticated_.erase(prefix);
      unauthenticated_.erase(prefix);
    }
  }
  if (status == S::DISCOVERED_PARTICIPANT) {
    // A flockmap process of another protocol version is never heard: its samples would
    // not mean what ours do. (One that announces nothing, a tool, is judged by its samples.)
    std::uint32_t protocol = 0;
    std::uint64_t hash = 0;
    if (parse_participant_user_data(user_data, protocol, hash) &&
        protocol != wire::PROTOCOL_VERSION) {
      if (other_versions_.insert(name).second) {
        spdlog::error("{} speaks protocol version {}, this process version {}: everything it "
                      "sends is refused",
                      name, protocol, wire::PROTOCOL_VERSION);
      }
      return;
    }
    names_.discovered(name, prefix, agent_of(name));
    bus_.on_participant(name, true);
  } else if (status == S::REMOVED_PARTICIPANT || status == S::DROPPED_PARTICIPANT) {
    const auto left = names_.left(name, prefix, agent_of(name));
    // Under --secure a participant that takes over a name holds that name's certificate: the
    // same process, made anew after a pause (DdsBus::reopen), whose old participant's lease
    // ran out here after the new one was heard (its deletion is not always heard). No loss.
    // Nor when a participant of the same process takes the name over: a participant made
    // anew next to one that is wedged (whose lease runs out here, or which it deletes).
    if (left.bound && !(left.taken_over && (secure_ || left.same_process))) {
      bus_.on_participant_left(name, status == S::DROPPED_PARTICIPANT);
    }
    if (left.taken_over) bus_.on_participant(name, true);
  }
  ++bus_.events_;
}

}  // namespace flockmap::dds
