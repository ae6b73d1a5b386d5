#pragma once

// DdsBus's Fast DDS side: the participant, topics, readers and writers, and what a listener
// thread hands to the owner's thread. Private to the bus (dds_bus.cpp and bus_impl.cpp): what
// each topic's samples mean, and the inbox and mailbox, are in dds_bus.cpp.

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <spdlog/spdlog.h>

#include <fastdds/rtps/participant/ParticipantDiscoveryInfo.h>
#include <fastdds/rtps/writer/WriterDiscoveryInfo.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include "flockmap/dds/dds_bus.hpp"
#include "flockmap/dds/topics.hpp"
#include "guarded.hpp"  // take_refusal
#include "name_binding.hpp"

namespace flockmap::dds {

namespace fdds = eprosima::fastdds::dds;
namespace frtps = eprosima::fastrtps::rtps;

namespace detail {
// The agent id in a participant name "flockmap-agent-K", or -1.
core::AgentId agent_of(const std::string& name);

/// Under --secure, whom a writer speaks for: the one partition of its publisher that is a
/// role's name (flockmap-agent-K, flockmap-leader, flockmap-monitor), which access control
/// grants only to the certificate of that name (docs/SECURITY.md). Other partitions (tiles,
/// say) are passed over. None, or two role names: nobody (name "", agent -1).
Sender sender_of_partitions(const std::vector<std::string>& partitions);

// With max_blocking_time 1 s: about as long as a dead reader's lease (DdsOptions).
inline constexpr int kWriteAttempts = 30;

/// Every topic is reliable and keep-last, sized by its QosPlan (topics.hpp).
fdds::DataWriterQos writer_qos(const QosPlan& plan, int agents, double heartbeat_seconds);
/// `largest`: the longest payload a genuine sample of the topic takes (largest_sample_bytes).
fdds::DataReaderQos reader_qos(const QosPlan& plan, std::size_t largest);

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

inline core::AgentId claimed(const std::vector<protocol::Pose>& track) {
  return track.empty() ? -1 : track.front().agent;
}
template <class Msg>
auto claimed(const Msg& m) -> decltype(m.agent) {
  return m.agent;
}
inline core::AgentId claimed(const protocol::LeaderCommand& /*m*/) { return -1; }
inline core::AgentId claimed(const protocol::LeaderState& /*m*/) { return -1; }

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
}  // namespace detail

using detail::agent_of;
using detail::Apply;
using detail::Convert;
using detail::Delivery;
using detail::kWriteAttempts;
using detail::reader_qos;
using detail::take_refusal;
using detail::Sender;
using detail::writer_qos;

class DdsBus::Impl {
 public:
  Impl(DdsBus& bus, const DdsOptions& options);
  ~Impl();
  /// Deletes the participant and all in it at once (DdsBus::reopen): no listener runs after.
  void close();

  /// Set when the bus left this participant for a new one because it was wedged
  /// (DdsBus::abandon): its listeners hand nothing more to the bus, which may be gone.
  std::atomic<bool> abandoned_{false};
  /// Test hook (FLOCKMAP_TEST_WEDGE): the next pulse blocks Fast DDS's event thread for good,
  /// as its deadlock does (Pulse).
  std::atomic<bool> wedge_{false};
  /// From a DDS thread: DdsBus::enqueue, unless this participant was abandoned.
  void enqueue(std::function<void()> delivery, core::AgentId agent) {
    if (abandoned_.load(std::memory_order_acquire)) return;
    bus_.enqueue(std::move(delivery), agent);
  }
  /// Runs `job` on this participant's own thread and waits for it, unless the bus finds the
  /// participant wedged meanwhile (DdsBus::wedged): then returns false, and the job stays
  /// where it hangs. For the Fast DDS calls that take discovery's lock and may wait for the
  /// event thread (moving an endpoint to other partitions, deleting one, making one): in
  /// Fast DDS 2.9.1 such a call and the event thread can deadlock (eProsima/Fast-DDS#6502),
  /// and the owner's thread must not be the one that hangs. Exceptions of `job` are thrown
  /// here.
  bool bounded(const std::function<void()>& job);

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
    // Only a reader of a topic whose liveliness is asserted (QosPlan::asserted) listens for
    // it: whether its writers' processes still run (PeerTracker::running).
    void on_liveliness_changed(fdds::DataReader* /*reader*/,
                               const eprosima::fastrtps::LivelinessChangedStatus& status) override {
      try {
        const frtps::GUID_t writer = frtps::iHandle2GUID(status.last_publication_handle);
        impl_.enqueue([&impl = impl_, writer, alive = status.alive_count_change,
                       not_alive = status.not_alive_count_change] {
          impl.liveliness_changed(writer, alive, not_alive);
        },
                      -1);
      } catch (const std::exception& e) {
        impl_.listener_failed(topic_, e.what());
      } catch (...) {
        impl_.listener_failed(topic_, "an unknown exception");
      }
    }
    void on_data_available(fdds::DataReader* reader) override {
      // No exception leaves a DDS callback (it would end the process, on a thread that is not
      // ours): one is reported as a sample refused, and the next sample is taken as usual.
      if (impl_.abandoned_.load(std::memory_order_acquire)) return;  // converting needs the bus
      try {
        take_all(reader);
      } catch (const std::exception& e) {
        impl_.listener_failed(topic_, e.what());
      } catch (...) {
        impl_.listener_failed(topic_, "an unknown exception");
      }
    }

   private:
    void take_all(fdds::DataReader* reader) {
      // One object per type and thread, reused: see to_wire().
      static thread_local Wire w;
      fdds::SampleInfo info;
      take_refusal();  // one of another sample (deserialised elsewhere on this thread)
      while (reader->take_next_sample(&w, &info) == ReturnCode_t::RETCODE_OK) {
        const std::string refused = take_refusal();
        if (!info.valid_data) continue;
        const frtps::GUID_t& writer = info.sample_identity.writer_guid();
        const auto prefix = writer.guidPrefix;
        if (prefix == impl_.own_prefix_) continue;  // already in the mailbox (see post())
        Delivery d = refused.empty()
                         ? convert_(w)
                         : Delivery{[refused](const Sender&) { return refused; }, -1};
        if (impl_.secure_) {
          // The sender is whom the writer's partition says, as discovery announced it: Fast
          // DDS 2.9 notifies a writer's discovery before it pairs the writer with our readers
          // (PDP::addWriterProxyData), so it is known by the time its first sample comes.
          impl_.enqueue(
              [&impl = impl_, topic = &topic_, sender = impl_.writer_identity(writer),
               apply = std::move(d.apply)] { impl.deliver_from(*topic, sender, apply); },
              d.agent);
          continue;
        }
        impl_.enqueue(
            [&impl = impl_, topic = &topic_, prefix, apply = std::move(d.apply)] {
              impl.deliver(*topic, prefix, apply);
            },
            d.agent);
      }
    }

    Impl& impl_;
    const std::string topic_;
    Convert<Wire> convert_;
  };

  // From a listener's thread: an exception ended its callback. Reported on the owner's thread
  // as a refused sample of `topic` (empty: a participant announcement, only logged).
  void listener_failed(const std::string& topic, const char* what) noexcept {
    try {
      enqueue(
          [this, topic, why = std::string("could not be taken in: ") + what] {
            if (topic.empty()) {
              spdlog::warn("a participant announcement {}", why);
            } else {
              bus_.note_rejected(topic, why);
            }
          },
          -1);
    } catch (...) {
      // Out of memory, most likely: nothing more can be done on this thread.
    }
  }

  // On the owner's thread: a sample from the participant of `prefix`.
  void deliver(const std::string& topic, const frtps::GuidPrefix_t& prefix, const Apply& apply) {
    deliver_from(topic, sender_of(prefix), apply);
  }
  void deliver_from(const std::string& topic, const Sender& sender, const Apply& apply) {
    ++bus_.counters_.at(topic).received;
    std::string why;
    try {
      why = apply(sender);
    } catch (const std::exception& e) {
      why = std::string("could not be taken in: ") + e.what();  // a sample never ends a run
    }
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
      try {
        std::vector<std::uint8_t> user_data(info.info.m_userData.begin(),
                                            info.info.m_userData.end());
        impl_.enqueue(
            [&impl = impl_, name = info.info.m_participantName.to_string(),
             prefix = info.info.m_guid.guidPrefix, status = info.status,
             user_data = std::move(user_data)] {
              impl.on_participant(name, prefix, status, user_data);
            },
            -1);
      } catch (const std::exception& e) {
        impl_.listener_failed("", e.what());  // see Reader::on_data_available
      } catch (...) {
        impl_.listener_failed("", "an unknown exception");
      }
    }

    // Under --secure: a participant's handshake succeeded (or failed). Only one that passed
    // is heard of at all (on_participant): Fast DDS 2.9 reports the discovery of one without
    // a certificate too (measured: an impostor named flockmap-leader stopped a secure run as
    // a squatter), and its announcement, names included, is anyone's to send.
    void onParticipantAuthentication(fdds::DomainParticipant* /*p*/,
                                     frtps::ParticipantAuthenticationInfo&& info) override {
      if (!impl_.secure_) return;
      try {
        const bool ok =
            info.status == frtps::ParticipantAuthenticationInfo::AUTHORIZED_PARTICIPANT;
        impl_.enqueue([&impl = impl_, prefix = info.guid.guidPrefix,
                       ok] { impl.on_authentication(prefix, ok); },
                      -1);
      } catch (const std::exception& e) {
        impl_.listener_failed("", e.what());
      } catch (...) {
        impl_.listener_failed("", "an unknown exception");
      }
    }

    // Under --secure: whom each remote writer speaks for (writer_identity()).
    void on_publisher_discovery(fdds::DomainParticipant* /*p*/,
                                frtps::WriterDiscoveryInfo&& info) override {
      if (!impl_.secure_) return;
      try {
        impl_.writer_discovered(info);
      } catch (const std::exception& e) {
        impl_.listener_failed("", e.what());
      } catch (...) {
        impl_.listener_failed("", "an unknown exception");
      }
    }

   private:
    Impl& impl_;
  };

  // Under --secure, from a discovery thread: a remote writer discovered, changed or gone.
  void writer_discovered(const frtps::WriterDiscoveryInfo& info);
  // Under --secure, from a listener thread: whom `writer` speaks for (nobody if unknown).
  Sender writer_identity(const frtps::GUID_t& writer) const {
    std::lock_guard<std::mutex> held(writers_mutex_);
    const auto it = writer_identity_.find(writer);
    return it == writer_identity_.end() ? Sender{} : it->second;
  }

  // On the owner's thread: the liveliness of a remote writer changed (Reader's deltas).
  void liveliness_changed(const frtps::GUID_t& writer, int alive_change, int not_alive_change);

  // On the owner's thread, under --secure: the handshake with participant `prefix` ended.
  void on_authentication(const frtps::GuidPrefix_t& prefix, bool ok);

  // On the owner's thread: a participant discovered, or gone.
  void on_participant(const std::string& name, const frtps::GuidPrefix_t& prefix,
                      frtps::ParticipantDiscoveryInfo::DISCOVERY_STATUS status,
                      const std::vector<std::uint8_t>& user_data);

  const Sender& sender_of(const frtps::GuidPrefix_t& prefix) const {
    return names_.sender_of(prefix);
  }

  template <class PubSub>
  fdds::Topic* topic(const std::string& name);
  template <class Wire>
  void add_reader(const std::string& topic_name, fdds::TopicDescription* description,
                  Convert<Wire> convert, fdds::Subscriber* subscriber = nullptr);
  /// A writer of `topic_name` on `publisher` (publisher_ if null).
  void add_writer(const std::string& topic_name, fdds::Publisher* publisher = nullptr);
  /// A writer of `topic_name` on publisher_, made when the first sample is written: for a
  /// topic that few processes ever write, whose writer, made at start in every one, would be
  /// matched with every reader (N^2 reliable pairs, each with its heartbeats and
  /// acknowledgements) to carry nothing.
  void add_writer_on_first_write(const std::string& topic_name) {
    on_first_write_.insert(topic_name);
  }
  /// A publisher in the partition of this process's name alone (publisher_ under --secure,
  /// where every writer is in it already).
  fdds::Publisher* own_publisher();
  /// A subscriber that reads only what the leader's own_publisher() writes.
  fdds::Subscriber* leader_subscriber();
  /// The QoS of a writer of `topic` (its QosPlan, sized from the swarm, and the heartbeat).
  fdds::DataWriterQos writer_qos_of(const std::string& topic) const {
    return writer_qos(qos_plan(topic, bus_.limits_), bus_.limits_.agents, heartbeat_seconds_);
  }
  /// Neighbour-only poses (Limits::locality): an agent's pose and consensus writers on a
  /// publisher of its own whose partition is its tile, its beacon writer (kPoseBeacon) in
  /// kBeaconPartition, and the subscriber for its pose and consensus readers (tiles around
  /// it, and the beacons). The partitions are set by move_tiles() once the agent knows where
  /// it is.
  fdds::Subscriber* add_tile_endpoints();
  /// The agent moved to other tiles (PoseRing::update): its pose and consensus writers into
  /// `tile`, its readers of both onto `around`. Fast DDS announces the change and matches
  /// again; a newly matched writer sends its history (transient local).
  /// Either may be absent (not moved). Returns false if the participant was found wedged
  /// meanwhile (bounded()); the job keeps its own copies, since it may go on after that.
  bool move_tiles(std::optional<protocol::Tile> tile,
                  std::optional<std::vector<protocol::Tile>> around);
  void move_tiles_now(const std::optional<protocol::Tile>& tile,
                      const std::optional<std::vector<protocol::Tile>>& around);

  /// The event thread's pulse. Fast DDS runs every timer of a participant on one thread (its
  /// ResourceEvent): heartbeats, acknowledgements, announcements, lease checks, and the
  /// offered deadline of the config writer (kPulse), whose missed deadline it reports here
  /// every period once the writer has written. A participant whose pulse stops while the
  /// process runs is in Fast DDS's deadlock (DdsBus::watch_pauses).
  class Pulse final : public fdds::DataWriterListener {
   public:
    explicit Pulse(Impl& impl) : impl_(impl) {}
    void on_offered_deadline_missed(fdds::DataWriter* /*writer*/,
                                    const fdds::OfferedDeadlineMissedStatus& /*s*/) override {
      if (impl_.abandoned_.load(std::memory_order_acquire)) return;
      if (impl_.wedge_.load(std::memory_order_acquire)) {
        spdlog::warn("FLOCKMAP_TEST_WEDGE: blocking this participant's event thread for good");
        // As in the deadlock: waiting, without a deadline, for what never comes.
        std::mutex never;
        std::condition_variable comes;
        std::unique_lock<std::mutex> held(never);
        comes.wait(held, [] { return false; });
      }
      impl_.bus_.event_pulse();
    }

   private:
    Impl& impl_;
  };
  /// How often the pulse beats.
  static constexpr double kPulse = 0.5;
  /// The config writer, with the pulse (every process but a tool has one).
  void add_pulse_writer(fdds::Publisher* publisher);

  /// bounded()'s thread and the job it runs.
  struct Mover {
    std::thread thread;
    std::mutex mutex;
    std::condition_variable changed;
    std::function<void()> job;  ///< to run (empty: none)
    bool done = true;
    bool stop = false;
    std::exception_ptr error;
    void run();
  };
  std::unique_ptr<Mover> mover_;

  DdsBus& bus_;
  ParticipantListener participant_listener_;
  Pulse pulse_{*this};
  double heartbeat_seconds_;  ///< DdsOptions::heartbeat_seconds, for every writer
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  fdds::Publisher* tile_publisher_ = nullptr;  ///< with locality: the pose and consensus writers'
  fdds::Subscriber* tile_subscriber_ = nullptr;  ///< with locality: the pose and consensus readers'
  std::map<std::string, fdds::Topic*> topics_;
  std::map<std::string, fdds::DataWriter*> writers_;
  std::set<std::string> on_first_write_;  ///< topics written through a writer made on demand
  std::vector<std::unique_ptr<fdds::DataReaderListener>> listeners_;
  /// Every reader with what it takes to create it again (renew_endpoints()).
  struct ReaderEntry {
    fdds::TopicDescription* description;
    fdds::DataReaderQos qos;
    fdds::StatusMask mask;
    fdds::DataReaderListener* listener;
    fdds::DataReader* reader;
  };
  std::vector<ReaderEntry> readers_;

  /// Deletes and creates again every reader and writer of this participant: new endpoints,
  /// matched afresh by everyone. A process that was paused past its lease comes back with
  /// reliable state its peers have forgotten (they dropped it and matched it again; it did
  /// not): measured here, its samples then stopped reaching some of them for good.
  /// Returns false if the participant was found wedged meanwhile (bounded()).
  bool renew_endpoints();
  void renew_endpoints_now();
  detail::NameBinding names_;
  std::set<std::string> other_versions_;  ///< participants refused for their protocol version
  std::string own_name_;
  frtps::GuidPrefix_t own_prefix_;
  /// --secure: writers in the partition of this process's name, readers of every partition,
  /// and a sample's sender taken from its writer's partition (writer_identity_).
  bool secure_ = false;
  /// Under --secure (owner's thread): the participants that passed the handshake, and those
  /// discovered before it ended, heard of once they pass.
  std::set<frtps::GuidPrefix_t> authenticated_;
  struct Pending {
    std::string name;
    std::vector<std::uint8_t> user_data;
  };
  std::map<frtps::GuidPrefix_t, Pending> unauthenticated_;
  mutable std::mutex writers_mutex_;
  std::map<frtps::GUID_t, Sender> writer_identity_;
};

template <class Wire>
void DdsBus::Impl::add_reader(const std::string& topic_name, fdds::TopicDescription* description,
                              Convert<Wire> convert, fdds::Subscriber* subscriber) {
  auto listener = std::make_unique<Reader<Wire>>(*this, topic_name, std::move(convert));
  if (subscriber == nullptr) subscriber = subscriber_;
  const QosPlan plan = qos_plan(topic_name, bus_.limits_);
  const fdds::DataReaderQos qos = reader_qos(plan, largest_sample_bytes<Wire>(bus_.limits_));
  fdds::StatusMask mask = fdds::StatusMask::data_available();
  if (plan.asserted) mask << fdds::StatusMask::liveliness_changed();
  fdds::DataReader* r = subscriber->create_datareader(description, qos, listener.get(), mask);
  if (r == nullptr) throw std::runtime_error("could not create the DDS reader of " + topic_name);
  readers_.push_back({description, qos, mask, listener.get(), r});
  listeners_.push_back(std::move(listener));
}

template <class Wire>
void DdsBus::Impl::write(const std::string& topic, const Wire& w) {
  auto it = writers_.find(topic);
  if (it == writers_.end() && on_first_write_.count(topic) > 0) {
    // Not from this thread: see bounded(). The sample is written again by the participant
    // that replaces a wedged one (DdsBus::reopen).
    if (!bounded([this, topic] { add_writer(topic); })) return;
    it = writers_.find(topic);
  }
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

}  // namespace flockmap::dds
