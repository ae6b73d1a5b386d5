#include "flockmap/dds/dds_bus.hpp"

#include <algorithm>
#include <chrono>
#include <functional>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <utility>

#include <spdlog/spdlog.h>

#include <fastdds/rtps/participant/ParticipantDiscoveryInfo.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/ContentFilteredTopic.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "flockmap/dds/topics.hpp"
#include "flockmapPubSubTypes.h"
#include "flockmapTypeObject.h"
#include "name_binding.hpp"
#include "recipient_filter.hpp"

namespace flockmap::dds {

namespace fdds = eprosima::fastdds::dds;
namespace frtps = eprosima::fastrtps::rtps;

std::string participant_name(Role role, core::AgentId id) {
  switch (role) {
    case Role::agent:
      return "flockmap-agent-" + std::to_string(id);
    case Role::leader:
      return "flockmap-leader";
    case Role::monitor:
      return "flockmap-monitor";
    case Role::tool:
      return "flockmap-tool";
  }
  return "?";
}

namespace {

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

// A scenario file far larger than any real one; a longer announcement is refused.
constexpr std::size_t kMaxScenarioBytes = 1 << 20;

// With max_blocking_time 1 s: about as long as a dead reader's lease (DdsOptions).
constexpr int kWriteAttempts = 30;

fdds::DataWriterQos writer_qos(const QosPlan& plan, int agents) {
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
  // A lost fragment must not stall a lock-step round for the default 3 s.
  q.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 20'000'000);
  q.reliable_writer_qos().times.nackResponseDelay = eprosima::fastrtps::Duration_t(0, 0);
  q.writer_resource_limits().reader_filters_allocation =
      eprosima::fastrtps::ResourceLimitedContainerConfig(0, static_cast<std::size_t>(agents) + 8,
                                                         1);
  q.writer_resource_limits().matched_subscriber_allocation =
      eprosima::fastrtps::ResourceLimitedContainerConfig(0, static_cast<std::size_t>(agents) + 16,
                                                         1);
  return q;
}

fdds::DataReaderQos reader_qos(const QosPlan& plan) {
  fdds::DataReaderQos q = fdds::DATAREADER_QOS_DEFAULT;
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  q.durability().kind =
      plan.transient_local ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  q.history().depth = plan.depth;
  q.resource_limits().max_instances = plan.reader_instances;
  q.resource_limits().max_samples_per_instance = plan.depth;
  q.resource_limits().max_samples = (plan.reader_instances + 1) * plan.depth;
  q.resource_limits().allocated_samples = std::min(q.resource_limits().max_samples, 64);
  q.endpoint().history_memory_policy = frtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  q.reliable_reader_qos().times.heartbeatResponseDelay = eprosima::fastrtps::Duration_t(0, 0);
  return q;
}

// The type support fastddsgen generates for Fast DDS 2.9 computes an instance's key in buffers
// of its own (m_keyBuffer, m_md5), and a participant has one such object per type: its writer
// calls getKey() on the writing thread while its reader's history calls it on a DDS thread.
// ThreadSanitizer caught the two filling the buffer at once (flockmap/config, in an agent),
// which can give a sample another instance's handle. One at a time.
template <class PubSub>
class KeyLocked final : public PubSub {
 public:
  bool getKey(void* data, frtps::InstanceHandle_t* handle, bool force_md5) override {
    std::lock_guard<std::mutex> held(mutex_);
    return PubSub::getKey(data, handle, force_md5);
  }

 private:
  std::mutex mutex_;
};

}  // namespace

// ---------------------------------------------------------------------------------------------

using detail::Sender;

namespace {

/// What a listener thread hands to the owner's thread (see DdsBus::enqueue): a sample that it
/// converted and checked on its own (from_wire), to be applied once the sender is known;
/// `apply` returns "" or why the sample was refused. `agent` is who the sample says it is
/// from (-1: not an agent's), used only to decide whether to wake the owner.
using Apply = std::function<std::string(const Sender&)>;
struct Delivery {
  Apply apply;
  core::AgentId agent = -1;
};
template <class Wire>
using Convert = std::function<Delivery(const Wire&)>;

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

core::AgentId claimed(const std::vector<protocol::Pose>& track) {
  return track.empty() ? -1 : track.front().agent;
}
template <class Msg>
auto claimed(const Msg& m) -> decltype(m.agent) {
  return m.agent;
}
core::AgentId claimed(const protocol::LeaderCommand& /*m*/) { return -1; }
core::AgentId claimed(const protocol::LeaderState& /*m*/) { return -1; }

// A sample of message type Msg: from_wire on the listener's thread, then `then(m, sender)` on
// the owner's.
template <class Msg, class Wire, class Then>
Convert<Wire> checked(const Limits& limits, Then then) {
  return [limits, then](const Wire& w) -> Delivery {
    Msg m;
    std::string why = from_wire(w, limits, m);
    if (!why.empty()) return {[why](const Sender&) { return why; }, -1};
    const core::AgentId agent = claimed(m);
    return {[then, m = std::move(m)](const Sender& sender) mutable { return then(m, sender); },
            agent};
  };
}

}  // namespace

class DdsBus::Impl {
 public:
  Impl(DdsBus& bus, const DdsOptions& options);
  ~Impl();

  template <class Wire>
  void write(const std::string& topic, const Wire& w);
  void count_bytes(const std::string& topic, std::size_t bytes) {
    bus_.counters_.at(topic).bytes_sent += bytes;
  }
  // Converts and writes, through one wire object per type and thread (see to_wire()).
  template <class Msg>
  void send(const std::string& topic, const Msg& m) {
    using Wire = typename WireOf<Msg>::type;
    static thread_local Wire w;
    to_wire(m, w);
    count_bytes(topic, Wire::getCdrSerializedSize(w) + 4);
    write(topic, w);
  }

  // Typed reader: takes every sample and converts it on the DDS thread, and hands it to the
  // owner's thread (the bus's inbox), which applies it knowing who sent it.
  template <class Wire>
  class Reader final : public fdds::DataReaderListener {
   public:
    Reader(Impl& impl, std::string topic, Convert<Wire> convert)
        : impl_(impl), topic_(std::move(topic)), convert_(std::move(convert)) {}
    void on_data_available(fdds::DataReader* reader) override {
      // One object per type and thread, reused: see to_wire().
      static thread_local Wire w;
      fdds::SampleInfo info;
      while (reader->take_next_sample(&w, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        const auto prefix = info.sample_identity.writer_guid().guidPrefix;
        if (prefix == impl_.own_prefix_) continue;  // already in the mailbox (see post())
        Delivery d = convert_(w);
        impl_.bus_.enqueue(
            [&impl = impl_, topic = &topic_, prefix, apply = std::move(d.apply)] {
              impl.deliver(*topic, prefix, apply);
            },
            d.agent);
      }
    }

   private:
    Impl& impl_;
    const std::string topic_;
    Convert<Wire> convert_;
  };

  // On the owner's thread: a sample from the participant of `prefix`.
  void deliver(const std::string& topic, const frtps::GuidPrefix_t& prefix, const Apply& apply) {
    const Sender& sender = sender_of(prefix);
    ++bus_.counters_.at(topic).received;
    const std::string why = apply(sender);
    if (!why.empty()) {
      bus_.note_rejected(topic, why);  // changes nothing a runner waits for
    } else {
      bus_.on_accepted(sender.agent);
    }
  }

  class ParticipantListener final : public fdds::DomainParticipantListener {
   public:
    explicit ParticipantListener(Impl& impl) : impl_(impl) {}
    void on_participant_discovery(fdds::DomainParticipant* /*p*/,
                                  frtps::ParticipantDiscoveryInfo&& info) override {
      std::vector<std::uint8_t> user_data(info.info.m_userData.begin(), info.info.m_userData.end());
      impl_.bus_.enqueue(
          [&impl = impl_, name = info.info.m_participantName.to_string(),
           prefix = info.info.m_guid.guidPrefix, status = info.status,
           user_data = std::move(user_data)] { impl.on_participant(name, prefix, status, user_data); },
          -1);
    }

   private:
    Impl& impl_;
  };

  // On the owner's thread: a participant discovered, or gone.
  void on_participant(const std::string& name, const frtps::GuidPrefix_t& prefix,
                      frtps::ParticipantDiscoveryInfo::DISCOVERY_STATUS status,
                      const std::vector<std::uint8_t>& user_data) {
    using S = frtps::ParticipantDiscoveryInfo::DISCOVERY_STATUS;
    spdlog::debug("participant {} ({}): {}", name, prefix_text(prefix), describe_status(status));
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
      if (left.bound) bus_.on_participant_left(name, status == S::DROPPED_PARTICIPANT);
      if (left.taken_over) bus_.on_participant(name, true);
    }
    ++bus_.events_;
  }

  const Sender& sender_of(const frtps::GuidPrefix_t& prefix) const {
    return names_.sender_of(prefix);
  }

  template <class PubSub>
  fdds::Topic* topic(const std::string& name);
  template <class Wire>
  void add_reader(const std::string& topic_name, fdds::TopicDescription* description,
                  Convert<Wire> convert);
  void add_writer(const std::string& topic_name);

  DdsBus& bus_;
  ParticipantListener participant_listener_;
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, fdds::Topic*> topics_;
  std::map<std::string, fdds::DataWriter*> writers_;
  std::vector<std::unique_ptr<fdds::DataReaderListener>> listeners_;
  /// Every reader with what it takes to create it again (renew_endpoints()).
  struct ReaderEntry {
    fdds::TopicDescription* description;
    fdds::DataReaderQos qos;
    fdds::DataReaderListener* listener;
    fdds::DataReader* reader;
  };
  std::vector<ReaderEntry> readers_;

  /// Deletes and creates again every reader and writer of this participant: new endpoints,
  /// matched afresh by everyone. A process that was paused past its lease comes back with
  /// reliable state its peers have forgotten (they dropped it and matched it again; it did
  /// not): measured here, its samples then stopped reaching some of them for good.
  void renew_endpoints();
  detail::NameBinding names_;
  std::set<std::string> other_versions_;  ///< participants refused for their protocol version
  std::string own_name_;
  frtps::GuidPrefix_t own_prefix_;
};

DdsBus::Impl::Impl(DdsBus& bus, const DdsOptions& options)
    : bus_(bus), participant_listener_(*this) {
  registerflockmapTypes();  // type objects, announced in discovery for tools
  own_name_ = participant_name(bus.role_, bus.id_);
  participant_ = create_participant(options, own_name_, &participant_listener_);
  own_prefix_ = participant_->guid().guidPrefix;
  register_recipient_filter(participant_);  // the agents' readers and the leader's writer
  publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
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
  // Let what was written reach its readers before the participant goes (the last estimates
  // matter to the monitor), but never wait long for a reader that is gone.
  for (auto& [name, w] : writers_)
    w->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
  destroy_participant(participant_);
}

template <class PubSub>
fdds::Topic* DdsBus::Impl::topic(const std::string& name) {
  fdds::TypeSupport type(new KeyLocked<PubSub>());
  type->auto_fill_type_object(true);
  type->auto_fill_type_information(true);
  if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("could not register the DDS type of " + name);
  }
  fdds::Topic* t = participant_->create_topic(name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  if (t == nullptr) throw std::runtime_error("could not create the DDS topic " + name);
  topics_[name] = t;
  return t;
}

void DdsBus::Impl::add_writer(const std::string& topic_name) {
  const QosPlan plan = qos_plan(topic_name, bus_.limits_);
  fdds::DataWriter* w =
      publisher_->create_datawriter(topics_.at(topic_name), writer_qos(plan, bus_.limits_.agents));
  if (w == nullptr) throw std::runtime_error("could not create the DDS writer of " + topic_name);
  writers_[topic_name] = w;
}

template <class Wire>
void DdsBus::Impl::add_reader(const std::string& topic_name, fdds::TopicDescription* description,
                              Convert<Wire> convert) {
  auto listener = std::make_unique<Reader<Wire>>(*this, topic_name, std::move(convert));
  const QosPlan plan = qos_plan(topic_name, bus_.limits_);
  const fdds::DataReaderQos qos = reader_qos(plan);
  fdds::DataReader* r = subscriber_->create_datareader(description, qos, listener.get(),
                                                       fdds::StatusMask::data_available());
  if (r == nullptr) throw std::runtime_error("could not create the DDS reader of " + topic_name);
  readers_.push_back({description, qos, listener.get(), r});
  listeners_.push_back(std::move(listener));
}

void DdsBus::Impl::renew_endpoints() {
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
    publisher_->delete_datawriter(w);
    w = publisher_->create_datawriter(t, qos);
    if (w == nullptr) throw std::runtime_error("could not create the DDS writer of " + name + " again");
  }
  for (auto& r : readers_) {
    subscriber_->delete_datareader(r.reader);
    r.reader = subscriber_->create_datareader(r.description, r.qos, r.listener,
                                              fdds::StatusMask::data_available());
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

template <class Wire>
void DdsBus::Impl::write(const std::string& topic, const Wire& w) {
  const auto it = writers_.find(topic);
  if (it == writers_.end()) throw std::logic_error("this process does not write " + topic);
  // Fast DDS 2.9: write(void*) returns a bool. It fails when the writer cannot take the
  // sample within max_blocking_time, for instance while a reader that died (kill -9) still
  // counts as matched until its lease runs out. A lost sample would stall the lock-step
  // swarm, so try again for a while; say so if it never goes through.
  // write() takes a void* but only reads the sample.
  void* sample = const_cast<Wire*>(&w);
  for (int attempt = 1; !it->second->write(sample); ++attempt) {
    if (attempt == 1) spdlog::warn("writing a sample on {} is blocked; retrying", topic);
    if (attempt >= kWriteAttempts) {
      spdlog::error("writing a sample on {} failed {} times; it is lost", topic, attempt);
      return;
    }
  }
}

// ---------------------------------------------------------------------------------------------

DdsBus::DdsBus(const DdsOptions& options, Role role, core::AgentId id, const Limits& limits)
    : role_(role),
      id_(id),
      limits_(limits),
      peers_(role == Role::agent ? id : -1, limits.agents, limits.steps) {
  // Every counter exists before the first reader does (deliver() looks them up).
  for (const char* t : {kPoseTopic, kTrackTopic, kConsensusTopic, kLeaderTopic, kRoleTopic,
                        kLeaderStateTopic, kMeasurementTopic, kEstimateTopic, kMapTopic,
                        kConfigTopic}) {
    counters_[t];
  }
  impl_ = std::make_unique<Impl>(*this, options);
  Impl& io = *impl_;

  // Accepts a message claiming `agent` only from the participant of that agent.
  auto from_agent = [](core::AgentId agent, const Sender& sender) {
    return sender.agent >= 0 && sender.agent == agent;
  };
  auto put = [this](auto&& m) -> std::string {
    return mailbox_.put(std::forward<decltype(m)>(m)) ? std::string()
                                                      : std::string("duplicate sample");
  };
  // An agent's sample, kept only from that agent's participant.
  auto agents_own = [this, from_agent, put](auto&& m, const Sender& sender) {
    if (!from_agent(m.agent, sender)) return std::string("wrong sender");
    return put(std::move(m));
  };

  // A pose of agent a at step s came (alone or in a track): how far it got.
  auto heard_pose = [this](core::AgentId a, core::Step s) { peers_.progressed(a, s, -1); };

  auto pose_reader = [&]() {
    io.add_reader<wire::Pose>(
        kPoseTopic, io.topics_.at(kPoseTopic),
        checked<protocol::Pose, wire::Pose>(
            limits_, [from_agent, heard_pose, put](protocol::Pose& m, const Sender& sender) {
              if (!from_agent(m.agent, sender)) return std::string("wrong sender");
              heard_pose(m.agent, m.step);
              return put(std::move(m));
            }));
  };

  // Poses in tracks, a few steps at a time: what the leader and the monitor read, so that
  // they keep out of the agents' every-step pose exchange.
  auto track_reader = [&]() {
    io.add_reader<wire::PoseTrack>(
        kTrackTopic, io.topics_.at(kTrackTopic),
        checked<std::vector<protocol::Pose>, wire::PoseTrack>(
            limits_, [this, from_agent, heard_pose](std::vector<protocol::Pose>& track,
                                                    const Sender& sender) {
              const core::AgentId a = track.front().agent;
              if (!from_agent(a, sender)) return std::string("wrong sender");
              heard_pose(a, track.back().step);
              int duplicates = 0;
              for (const protocol::Pose& m : track) duplicates += mailbox_.put(m) ? 0 : 1;
              return duplicates == 0 ? std::string() : std::string("duplicate sample");
            }));
  };

  // Every process of the swarm says which scenario it runs; every one but the leader checks
  // it against the leader's before step 0 (run_endpoint).
  if (role != Role::tool) {
    io.add_writer(kConfigTopic);
    io.add_reader<wire::ProcessConfig>(
        kConfigTopic, io.topics_.at(kConfigTopic),
        [this](const wire::ProcessConfig& w) -> Delivery {
          if (w.scenario().size() > kMaxScenarioBytes) {
            return {[](const Sender&) { return std::string("scenario too long"); }, -1};
          }
          return {[this, name = w.name(), scenario = w.scenario(),
                   version = w.version()](const Sender& sender) {
                    if (name != sender.name) return std::string("wrong sender");
                    if (sender.name == participant_name(Role::leader)) {
                      leader_config_.emplace(scenario, version);
                    }
                    return std::string();
                  },
                  -1};
        });
  }

  switch (role) {
    case Role::agent: {
      for (const char* t : {kPoseTopic, kTrackTopic, kConsensusTopic, kRoleTopic, kMeasurementTopic,
                            kEstimateTopic}) {
        io.add_writer(t);
      }
      pose_reader();
      io.add_reader<wire::Iterate>(
          kConsensusTopic, io.topics_.at(kConsensusTopic),
          checked<protocol::Iterate, wire::Iterate>(
              limits_, [this, from_agent, put](protocol::Iterate& m, const Sender& sender) {
                if (!from_agent(m.agent, sender)) return std::string("wrong sender");
                peers_.progressed(m.agent, m.step, m.round);
                return put(std::move(m));
              }));
      io.add_reader<wire::RoleAnnouncement>(
          kRoleTopic, io.topics_.at(kRoleTopic),
          checked<protocol::RoleAnnouncement, wire::RoleAnnouncement>(limits_, agents_own));
      // The leader's commands, filtered on the recipient before delivery: this reader never
      // holds another agent's command.
      fdds::ContentFilteredTopic* mine = io.participant_->create_contentfilteredtopic(
          std::string(kLeaderTopic) + "/" + participant_name(Role::agent, id),
          io.topics_.at(kLeaderTopic), kRecipientFilterExpression, {std::to_string(id)},
          kRecipientFilterClass);
      if (mine == nullptr) throw std::runtime_error("could not create the leader content filter");
      io.add_reader<wire::LeaderCommand>(
          kLeaderTopic, mine,
          checked<protocol::LeaderCommand, wire::LeaderCommand>(
              limits_, [this, put](protocol::LeaderCommand& m, const Sender& sender) {
                if (!accept_sender(kLeaderTopic, sender.name, participant_name(Role::leader))) {
                  return std::string("wrong sender");
                }
                if (m.recipient != id_)
                  return std::string("addressed to agent ") + std::to_string(m.recipient);
                return put(std::move(m));
              }));
      break;
    }
    case Role::leader:
      io.add_writer(kLeaderTopic);
      io.add_writer(kLeaderStateTopic);
      track_reader();
      // The monitor's progress, to pace the swarm (see LeaderRunner::set_gate).
      add_map_reader();
      break;
    case Role::monitor:
    case Role::tool:
      if (role == Role::monitor) io.add_writer(kMapTopic);
      track_reader();
      io.add_reader<wire::LeaderState>(
          kLeaderStateTopic, io.topics_.at(kLeaderStateTopic),
          checked<protocol::LeaderState, wire::LeaderState>(
              limits_, [this, put](protocol::LeaderState& m, const Sender& sender) {
                if (!accept_sender(kLeaderStateTopic, sender.name,
                                   participant_name(Role::leader))) {
                  return std::string("wrong sender");
                }
                return put(std::move(m));
              }));
      io.add_reader<wire::MeasurementReport>(
          kMeasurementTopic, io.topics_.at(kMeasurementTopic),
          checked<protocol::MeasurementReport, wire::MeasurementReport>(limits_, agents_own));
      io.add_reader<wire::EstimateReport>(
          kEstimateTopic, io.topics_.at(kEstimateTopic),
          checked<protocol::EstimateReport, wire::EstimateReport>(limits_, agents_own));
      break;
  }
}

void DdsBus::watch_map() {
  if (!map_read_) add_map_reader();
}

void DdsBus::add_map_reader() {
  map_read_ = true;
  impl_->add_reader<wire::GlobalMap>(
          kMapTopic, impl_->topics_.at(kMapTopic), [this](const wire::GlobalMap& w) -> Delivery {
            const core::Step step = w.step();
            return {[this, step](const Sender& sender) {
                      if (!accept_sender(kMapTopic, sender.name, participant_name(Role::monitor))) {
                        return std::string("wrong sender");
                      }
                      if (step < 0 || step >= limits_.steps) {
                        return std::string("step out of range");
                      }
                      monitor_step_ = std::max(monitor_step_, step);
                      return std::string();
                    },
                    -1};
          });
}

DdsBus::~DdsBus() { impl_.reset(); }

bool DdsBus::accept_sender(const std::string& /*topic*/, const std::string& sender,
                           const std::string& expected) {
  return sender == expected;
}

void DdsBus::note_rejected(const std::string& topic, const std::string& why) {
  ++counters_.at(topic).rejected;
  // Say so, but not a thousand times: the first few of each reason.
  const std::string key = topic + ": " + why;
  if (++reject_reasons_logged_[key] <= 3) {
    spdlog::warn(
        "rejected a sample on {}: {}{}", topic, why,
        reject_reasons_logged_[key] == 3 ? " (further ones of this kind are only counted)" : "");
  }
}

void DdsBus::on_participant(const std::string& name, bool /*alive*/) {
  peers_.participant_seen(name, agent_of(name));
}

void DdsBus::on_participant_left(const std::string& name, bool dropped) {
  peers_.participant_left(name, agent_of(name), dropped);
}

void DdsBus::await(const std::vector<core::AgentId>& agents) {
  std::lock_guard<std::mutex> held(inbox_mutex_);
  awaited_.assign(static_cast<std::size_t>(limits_.agents), 0);
  awaited_count_ = 0;
  for (core::AgentId a : agents) {
    if (a < 0 || a >= limits_.agents || awaited_[static_cast<std::size_t>(a)] != 0) continue;
    awaited_[static_cast<std::size_t>(a)] = 1;
    ++awaited_count_;
  }
}

void DdsBus::enqueue(std::function<void()> delivery, core::AgentId agent) {
  {
    std::lock_guard<std::mutex> held(inbox_mutex_);
    inbox_.push_back(std::move(delivery));
    // While the owner waits for samples of particular agents, only the last of them can
    // unblock it: one wake-up per round instead of one per sample. Anything else (a sample of
    // the leader or the monitor, a peer seen or gone) always wakes it, as does everything
    // when it waits for no agent. (`agent` is what the sample claims: a wrong claim costs a
    // wake-up or delays one by a tick, never a sample.)
    if (awaited_count_ > 0 && agent >= 0 && agent < limits_.agents) {
      auto& flag = awaited_[static_cast<std::size_t>(agent)];
      if (flag == 0) return;
      flag = 0;
      if (--awaited_count_ > 0) return;
    }
  }
  arrived_.notify_all();
}

void DdsBus::receive() {
  {
    std::lock_guard<std::mutex> held(inbox_mutex_);
    taking_.swap(inbox_);
  }
  for (auto& deliver : taking_) deliver();
  taking_.clear();
}

void DdsBus::on_accepted(core::AgentId sender) {
  if (sender >= 0) peers_.heard(sender);
  ++events_;
}

std::vector<core::AgentId> DdsBus::laggards(const std::vector<core::AgentId>& among) const {
  return peers_.laggards(among);
}

void DdsBus::declare_lost(core::AgentId a, const std::string& reason) {
  if (peers_.suspect(a, reason)) ++events_;
}

bool DdsBus::seen(Role r, core::AgentId id) const { return peers_.seen(participant_name(r, id)); }
bool DdsBus::gone(Role r, core::AgentId id) const { return peers_.gone(participant_name(r, id)); }

void DdsBus::wait(std::chrono::milliseconds timeout, std::uint64_t seen) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (true) {
    receive();
    if (events_ != seen) return;
    std::unique_lock<std::mutex> held(inbox_mutex_);
    arrived_.wait_until(held, deadline, [this] { return woken_ || !inbox_.empty(); });
    const bool woken = std::exchange(woken_, false);
    if (woken || inbox_.empty()) {  // woken, or timed out
      held.unlock();
      receive();
      return;
    }
  }
}

void DdsBus::wake() {
  {
    std::lock_guard<std::mutex> held(inbox_mutex_);
    woken_ = true;
  }
  arrived_.notify_all();
}

// Publishing happens from the runner. The sample goes into this process's own mailbox at once
// (it reads its own poses, iterates and roles) and into the outbox; flush() writes the outbox
// to DDS after the poll.
template <class Msg>
void DdsBus::post(const char* topic, const Msg& m, bool self_read) {
  ++counters_.at(topic).sent;
  if (self_read) mailbox_.put(m);
  outbox_.emplace_back([this, topic, m] { impl_->send(topic, m); });
}

void DdsBus::publish(const protocol::Pose& m) {
  post(kPoseTopic, m, true);
  // And, every few steps, the poses since the last track, for the monitor (see PoseTrack).
  // A track holds consecutive steps: an agent that rejoins further on starts a new one.
  if (!track_.empty() && m.step != track_.back().step + 1) {
    ++counters_.at(kTrackTopic).sent;
    outbox_.emplace_back([this, track = std::move(track_)] { impl_->send(kTrackTopic, track); });
    track_.clear();
  }
  track_.push_back(m);
  if (m.step % std::max(1, limits_.track_every) == 0 || m.step >= limits_.steps - 1) {
    ++counters_.at(kTrackTopic).sent;
    outbox_.emplace_back([this, track = std::move(track_)] { impl_->send(kTrackTopic, track); });
    track_.clear();
  }
}
void DdsBus::publish(const protocol::Iterate& m) { post(kConsensusTopic, m, role_ == Role::agent); }
void DdsBus::publish(const protocol::LeaderCommand& m) { post(kLeaderTopic, m, false); }
void DdsBus::publish(const protocol::RoleAnnouncement& m) {
  post(kRoleTopic, m, role_ == Role::agent);
}
void DdsBus::publish(const protocol::LeaderState& m) { post(kLeaderStateTopic, m, false); }
void DdsBus::publish(const protocol::MeasurementReport& m) { post(kMeasurementTopic, m, false); }
void DdsBus::publish(const protocol::EstimateReport& m) { post(kEstimateTopic, m, false); }

void DdsBus::publish_map(const wire::GlobalMap& m) {
  ++counters_.at(kMapTopic).sent;
  outbox_.emplace_back([this, m] {
    impl_->count_bytes(kMapTopic, wire::GlobalMap::getCdrSerializedSize(m) + 4);
    impl_->write(kMapTopic, m);
  });
}

void DdsBus::renew() {
  renew_ = true;
  spdlog::info("renewing this process's DDS readers and writers");
}

void DdsBus::publish_config(const std::string& scenario_yaml) {
  wire::ProcessConfig c;
  c.name(participant_name(role_, id_));
  c.version(wire::PROTOCOL_VERSION);
  c.scenario_hash(scenario_hash(scenario_yaml));
  c.scenario(scenario_yaml);
  if (role_ == Role::leader) leader_config_.emplace(scenario_yaml, wire::PROTOCOL_VERSION);
  ++counters_.at(kConfigTopic).sent;
  outbox_.emplace_back([this, c] { impl_->write(kConfigTopic, c); });
}

void DdsBus::flush() {
  std::vector<std::function<void()>> out;
  out.swap(outbox_);
  if (std::exchange(renew_, false)) impl_->renew_endpoints();
  for (auto& write : out) write();
}

// An agent hears its own samples too (DDS delivers them to its own readers); lookups read the
// mailbox, which holds everything accepted.
const protocol::Pose* DdsBus::pose(core::AgentId a, core::Step s) { return mailbox_.pose(a, s); }
const protocol::Iterate* DdsBus::iterate(core::AgentId a, core::Step s, int round) {
  return mailbox_.iterate(a, s, round);
}
const protocol::LeaderCommand* DdsBus::leader_command(core::Step s) {
  return mailbox_.leader_command(s);
}
bool DdsBus::role(core::AgentId a, core::Step s) { return mailbox_.role(a, s); }
const protocol::LeaderState* DdsBus::leader_state(core::Step s) { return mailbox_.leader_state(s); }
const protocol::MeasurementReport* DdsBus::measurement(core::AgentId a, core::Step s) {
  return mailbox_.measurement(a, s);
}
const protocol::EstimateReport* DdsBus::estimate(core::AgentId a, core::Step s) {
  return mailbox_.estimate(a, s);
}

bool DdsBus::suspected(core::AgentId a) { return peers_.suspected(a); }

const protocol::Pose* DdsBus::latest_pose(core::AgentId a) { return mailbox_.latest_pose(a); }
const protocol::RoleAnnouncement* DdsBus::join_request(core::AgentId a) {
  return mailbox_.join_request(a);
}

void DdsBus::release_before(core::Step step) { mailbox_.release_before(step); }

}  // namespace flockmap::dds
