// DdsBus: what each topic's samples mean (who may send them, what is kept), the inbox that
// hands them to the owner's thread, and the mailbox the runners read. The Fast DDS entities
// are in bus_impl.{hpp,cpp}.
#include "flockmap/dds/dds_bus.hpp"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdlib>
#include <functional>
#include <mutex>
#include <stdexcept>
#include <utility>

#include <spdlog/spdlog.h>

#include <fastdds/dds/topic/ContentFilteredTopic.hpp>

#include "bus_impl.hpp"
#include "flockmap/dds/topics.hpp"
#include "flockmapPubSubTypes.h"
#include "recipient_filter.hpp"
#include "thread_wait.hpp"

namespace flockmap::dds {

using detail::checked;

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
// Why the mailbox did not take a sample ("" if it did).
std::string why_refused(protocol::Mailbox::Put put) {
  switch (put) {
    case protocol::Mailbox::Put::added:
      return "";
    case protocol::Mailbox::Put::repeated:
      return "duplicate sample";
    case protocol::Mailbox::Put::conflict:
      return "a different sample for a key already held (the first one is kept)";
  }
  return "";
}
}  // namespace

// ---------------------------------------------------------------------------------------------

DdsBus::DdsBus(const DdsOptions& options, Role role, core::AgentId id, const Limits& limits)
    : role_(role),
      id_(id),
      limits_(limits),
      lease_seconds_(options.lease_seconds),
      peers_(role == Role::agent ? id : -1, limits.agents, limits.steps),
      may_iterate_(new std::atomic<bool>[static_cast<std::size_t>(std::max(0, limits.agents))]),
      options_(options) {
  for (core::AgentId a = 0; a < limits_.agents; ++a) {
    may_iterate_[static_cast<std::size_t>(a)].store(limits_.members < 0 || a < limits_.members,
                                                    std::memory_order_relaxed);
  }
  // Every counter exists before the first reader does (deliver() looks them up).
  for (const char* t : {kPoseTopic, kPoseBeacon, kTrackTopic, kConsensusTopic, kLeaderTopic, kRoleTopic,
                        kLeaderStateTopic, kMeasurementTopic, kEstimateTopic, kMapTopic,
                        kConfigTopic}) {
    counters_[t];
  }
  if (const char* wedge = std::getenv("FLOCKMAP_TEST_WEDGE");
      wedge != nullptr && role == Role::agent) {
    // Test hook (tests/dds/wedged_participant.sh): ID:STEP.
    const std::string w = wedge;
    const auto colon = w.find(':');
    if (colon != std::string::npos && w.substr(0, colon) == std::to_string(id)) {
      wedge_at_step_ = static_cast<core::Step>(std::strtol(w.c_str() + colon + 1, nullptr, 10));
    }
  }
  open();
  pause_watch_ = std::thread([this] { watch_pauses(); });
}

void DdsBus::open() {
  const Role role = role_;
  const core::AgentId id = id_;
  impl_ = std::make_unique<Impl>(*this, options_);
  Impl& io = *impl_;

  // Accepts a message claiming `agent` only from the participant of that agent.
  auto from_agent = [](core::AgentId agent, const Sender& sender) {
    return sender.agent >= 0 && sender.agent == agent;
  };
  auto put = [this](auto&& m) -> std::string {
    return why_refused(mailbox_.put(std::forward<decltype(m)>(m)));
  };
  // An agent's sample, kept only from that agent's participant.
  auto agents_own = [this, from_agent, put](auto&& m, const Sender& sender) {
    if (!from_agent(m.agent, sender)) return std::string("wrong sender");
    return put(std::move(m));
  };

  // A pose of agent a at step s came (alone or in a track): how far it got.
  auto heard_pose = [this](core::AgentId a, core::Step s) { peers_.progressed(a, s, -1); };

  auto pose_reader = [&](fdds::Subscriber* subscriber) {
    io.add_reader<wire::Pose>(
        kPoseTopic, io.topics_.at(kPoseTopic),
        checked<protocol::Pose, wire::Pose>(
            limits_, [this, from_agent, heard_pose, put](protocol::Pose& m, const Sender& sender) {
              if (!from_agent(m.agent, sender)) return std::string("wrong sender");
              heard_pose(m.agent, m.step);
              learn_admissions(m);
              return put(std::move(m));
            }),
        subscriber);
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
              std::string why;
              for (const protocol::Pose& m : track) {
                const std::string refused = why_refused(mailbox_.put(m));
                if (why.empty()) why = refused;
              }
              return why;
            }));
  };

  // Every process of the swarm says which scenario it runs, in the partition of its own name;
  // every one but the leader reads the leader's alone (partition flockmap-leader) and checks
  // its own against it before step 0 (run_endpoint). Read from every process, as until
  // 2026-12-18, the topic matched every pair of processes: N^2 reliable matches, and N^2
  // scenario texts of 4 kB at start-up, for the one that counts.
  if (role != Role::tool) io.add_pulse_writer(io.own_publisher());
  if (role != Role::tool && role != Role::leader) {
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
        },
        io.leader_subscriber());
  }

  switch (role) {
    case Role::agent: {
      for (const char* t : {kTrackTopic, kMeasurementTopic, kEstimateTopic}) io.add_writer(t);
      // Only the agents informed at step 0 and those asking to join announce a role: their
      // writers alone are made, when they first do. Made at start in every agent, every role
      // writer was matched with every agent's reader, N^2 reliable pairs carrying nothing
      // but the announcements of a few.
      io.add_writer_on_first_write(kRoleTopic);
      // With locality, poses and iterates in the tiles (add_tile_endpoints).
      fdds::Subscriber* tiles = nullptr;
      if (limits_.locality.enabled()) {
        tiles = io.add_tile_endpoints();
      } else {
        io.add_writer(kPoseTopic);
        io.add_writer(kConsensusTopic);
      }
      pose_reader(tiles);
      // Only the iterates that name this agent, filtered by their writers.
      fdds::ContentFilteredTopic* named = io.participant_->create_contentfilteredtopic(
          std::string(kConsensusTopic) + "/" + participant_name(Role::agent, id),
          io.topics_.at(kConsensusTopic), kNeighbourFilterExpression, {std::to_string(id)},
          kRecipientFilterClass);
      if (named == nullptr) throw std::runtime_error("could not create the consensus content filter");
      const Convert<wire::Iterate> iterate = checked<protocol::Iterate, wire::Iterate>(
          limits_, [this, from_agent, put](protocol::Iterate& m, const Sender& sender) {
            if (!from_agent(m.agent, sender)) return std::string("wrong sender");
            peers_.progressed(m.agent, m.step, m.round);
            return put(std::move(m));
          });
      io.add_reader<wire::Iterate>(
          kConsensusTopic, named,
          [this, iterate](const wire::Iterate& w) -> Delivery {
            const core::Step own = own_pose_step_.load(std::memory_order_acquire);
            if (w.step() <= own) {
              if (may_iterate(w.agent())) return iterate(w);
              return {[why = "an iterate of agent " + std::to_string(w.agent()) +
                             ", which is not a member and has sent no request to join nor "
                             "any pose, nor is it in any pose's view"](const Sender&) {
                        return why;
                      },
                      -1};
            }
            return {[why = "an iterate of step " + std::to_string(w.step()) +
                           ", after this agent's latest pose (step " + std::to_string(own) +
                           ")"](const Sender&) { return why; },
                    -1};
          },
          tiles);
      io.add_reader<wire::RoleAnnouncement>(
          kRoleTopic, io.topics_.at(kRoleTopic),
          checked<protocol::RoleAnnouncement, wire::RoleAnnouncement>(
              limits_,
              [this, from_agent, put](protocol::RoleAnnouncement& m, const Sender& sender) {
                if (!from_agent(m.agent, sender)) return std::string("wrong sender");
                // A request to join: a member that holds it may adopt the join (and then use
                // the joiner's iterates).
                if (m.join_at >= 0) let_in(m.agent);
                return put(std::move(m));
              }));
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

DdsBus::~DdsBus() {
  if (pause_watch_.joinable()) {
    {
      std::lock_guard<std::mutex> held(pause_mutex_);
      stopping_ = true;
    }
    pause_stop_.notify_all();
    pause_watch_.join();
  }
  // Deleting a wedged participant would wait for ever (see reopen).
  if (wedged()) {
    abandon(std::move(impl_));
  } else {
    impl_.reset();
  }
}

double DdsBus::wedged_after() const { return std::max(2.0, lease_seconds_ / 2.0); }

void DdsBus::event_pulse() {
  event_thread_.store(detail::this_thread_id(), std::memory_order_relaxed);
  pulses_.fetch_add(1, std::memory_order_release);
}

void DdsBus::watch_pauses() {
  // Ticks every 100 ms; a tick that comes more than a lease after the one before means the
  // process (all its threads) was not scheduled meanwhile: its peers have dropped it.
  constexpr auto kTick = std::chrono::milliseconds(100);
  const auto lease = std::chrono::duration<double>(lease_seconds_);
  const auto wedged_at = std::chrono::duration<double>(wedged_after());
  std::unique_lock<std::mutex> held(pause_mutex_);
  auto last = std::chrono::steady_clock::now();
  std::uint64_t seen = 0;
  std::chrono::duration<double> still{};  // how long the pulse has not moved while this ran
  while (!pause_stop_.wait_for(held, kTick, [this] { return stopping_; })) {
    const auto now = std::chrono::steady_clock::now();
    const std::chrono::duration<double> gap = now - last;
    last = now;
    if (gap > lease) {
      paused_for_.store(gap.count(), std::memory_order_release);
      wake();
    }
    // Fast DDS 2.9.1 can deadlock a participant (eProsima/Fast-DDS#6502, measured here three
    // times in six runs of 100 agents): a thread that moves a reader to other partitions, or
    // handles a peer's writer that moved, holds discovery's lock while it waits for the event
    // thread to finish its round of timers, and a lease check in that round waits for that
    // lock. Then every receive thread stops too (each message received takes that lock) and
    // the process is deaf and silent for good; its peers drop it a lease later. So: the
    // event thread's pulse (Impl::Pulse) stopping for wedged_after() while this thread runs.
    // Only the time this thread ran counts: a tick late by more than a second means the
    // process was not scheduled (SIGSTOP, a loaded machine), and its event thread no more.
    // And only while the event thread waits for a lock without a deadline (Linux: its
    // syscall): measured, with the pulse alone, 3 of the 6 peers of an agent paused 8 s
    // (dds_pause_rejoin, lease 3 s) took themselves for wedged.
    const std::uint64_t pulse = pulses_.load(std::memory_order_acquire);
    if (pulse != seen) {
      seen = pulse;
      still = {};
    } else if (pulse != 0 && gap <= std::chrono::seconds(1)) {
      const bool on_lock =
          still + gap <= std::chrono::seconds(1) ||
          !detail::waits_without_deadline(event_thread_.load(std::memory_order_relaxed)).empty();
      still = on_lock ? still + gap : std::chrono::duration<double>{};
    }
    if (pulse != 0 && !wedged() && still > wedged_at) {
      wedged_for_.store(still.count(), std::memory_order_release);
      wedged_.store(true, std::memory_order_release);
      wake();
    }
  }
}

void DdsBus::reopen(const std::string& why, bool wedged) {
  // A participant that was not scheduled for longer than its lease cannot be heard again as
  // it is (measured with tests/dds/pause_rejoin.sh, 7 agents, paused 8 s, lease 3 s):
  // - Fast DDS 2.9 does not authenticate again a participant it still holds as authenticated:
  //   a peer that dropped this one handshakes anew when it hears it again, and this one,
  //   which never dropped the peer, does not answer. Under --secure the resumed agent never
  //   received another sample (3 of 7 checks failed).
  // - Over shared memory, a writer whose push to this process's port timed out while it was
  //   stopped makes that port anew (its health check) and this process goes on listening to
  //   the old one: it hears nothing more, acknowledges nothing, and every reliable writer
  //   matched with it fills its history waiting for it. Without --secure the resumed agent
  //   never rejoined in 4 to 5 of 18 runs, and in one the whole swarm stalled 30 s at a time.
  // A new participant is a stranger to everyone, with ports of its own; the runner learns what
  // it missed from the others' samples as any process that comes back does (AgentRunner:
  // leave, and join again).
  // The same when every peer's lease ran out at once while this process ran: it went deaf
  // (a port its peers no longer write to, a firewall; on_participant_left), and its new
  // participant listens on new ports.
  spdlog::warn("{}; making its participant anew", why);
  // The new participant first, while the old one still holds its ports and shared-memory
  // segments: the new one takes others (made after the old one was gone, it took the same
  // UDP ports again, and an agent deaf on those stayed deaf: dds_deaf_agent). Peers hold the
  // name for the old one until it goes, then for the new one (NameBinding).
  std::unique_ptr<Impl> old = std::move(impl_);
  const bool had_map = std::exchange(map_read_, false);
  pulses_.store(0, std::memory_order_release);
  options_.ignore_own_process = true;  // the old one, and any left wedged before
  open();
  if (wedged) {
    // Deleting the old participant waits for its event thread, for ever. What its threads
    // had enqueued stays valid (abandon never frees it).
    abandon(std::move(old));
    wedged_.store(false, std::memory_order_release);
    ++wedges_;
    if (options_.secure.empty()) {
      // Without --secure each peer takes the new participant's samples for no one's until
      // the old one's lease runs out there (NameBinding), a lease after the last message it
      // had from it: at the latest a lease from now. Until then nothing is written (the
      // outbox is kept, flush): measured, written at once, the monitor refused the samples
      // of the steps until its own lease ran out, and waited for them in vain.
      hold_until_ = std::chrono::steady_clock::now() +
                    std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                        std::chrono::duration<double>(lease_seconds_ + 2.0));
      spdlog::info("holding what it writes for {:.0f} s, until every peer has let the wedged "
                   "participant go",
                   lease_seconds_ + 2.0);
    }
  } else {
    old->close();  // no DDS thread enqueues for it after this
    take_inbox();  // what its threads had enqueued refers to its objects: taken while they live
    old.reset();
  }
  // What made this one anew covers both: a pause the watch saw meanwhile, and the old
  // participant's leases running out (taken in just now) that a pause leaves behind.
  renew_ = false;  // its endpoints are new
  dropping_.clear();  // leases of the old participant's peers: they answer the new one
  peers_.forget_liveliness();  // as the old participant's readers saw it
  paused_for_.store(0.0, std::memory_order_release);
  if (had_map && !map_read_) add_map_reader();
  if (ring_.placed()) move_to_ring();
  // The scenario announcement (transient-local) went with the old participant's writer: a
  // process that comes later (a restarted monitor) checks its scenario against the leader's.
  if (config_yaml_) publish_config(*config_yaml_);
  // And all this agent wrote in its last two steps: the old participant's writers took
  // their histories with them, and a peer may still wait for one of those samples (one that
  // a deaf agent wrote after a tile move its peers' readers had not matched yet: they waited
  // for its last iterate of step 360 while the agent, made anew, waited for them at 361), or
  // the monitor still lack one (with poses and iterates alone, its map differed from sim's
  // from that step on). A process that had it takes it as a repeat.
  for (const auto& [step, send] : resend_) outbox_.push_back(send);
  ++reopens_;
  ++events_;
}

bool DdsBus::accept_sender(const std::string& /*topic*/, const std::string& sender,
                           const std::string& expected) {
  return sender == expected;
}

std::string DdsBus::name_taken_twice() const {
  const auto grace = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(1.5 * lease_seconds_));
  return impl_->names_.taken_twice(std::chrono::steady_clock::now(), grace,
                                   [](const std::string& name) {
                                     return agent_of(name) >= 0 ||
                                            name == participant_name(Role::leader) ||
                                            name == participant_name(Role::monitor);
                                   });
}

void DdsBus::note_rejected(const std::string& topic, const std::string& why) {
  ++counters_.at(topic).rejected;
  // Say so, but not a thousand times: the first few of each kind of reason. The kind is the
  // reason without its numbers, which a hostile peer chooses (keyed by the whole text, each
  // forged step made a new entry: the log and this table grew without bound), and there are
  // at most kReasonKinds of them; any other goes under one more.
  constexpr std::size_t kReasonKinds = 64;
  std::string key = topic + ": ";
  for (const char c : why) {
    if (std::isdigit(static_cast<unsigned char>(c)) == 0) key += c;
  }
  if (reject_reasons_logged_.count(key) == 0 && reject_reasons_logged_.size() >= kReasonKinds) {
    key = "(other reasons)";
  }
  const std::uint64_t seen = ++reject_reasons_logged_[key];
  if (seen <= 3) {
    spdlog::warn("rejected a sample on {}: {}{}", topic, why.substr(0, 200),
                 seen == 3 ? " (further ones of this kind are only counted)" : "");
  }
}

void DdsBus::on_participant(const std::string& name, bool /*alive*/) {
  dropping_.erase(name);  // it came back within the grace: no loss
  peers_.participant_seen(name, agent_of(name));
}

void DdsBus::on_participant_left(const std::string& name, bool dropped) {
  if (role_ != Role::agent || !dropped) {
    peers_.participant_left(name, agent_of(name), dropped);
    return;
  }
  // An agent takes a lease that ran out for a loss only after kDropGrace, in which it may
  // find that every other participant's ran out with it: then it is most likely deaf itself,
  // not they dead (measured: an agent whose ports a firewall cut off saw all six peers'
  // leases run out within 3 ms, went on alone to the last step, and never rejoined; a
  // shared-memory port its peers made anew does the same). Taken one at a time, the first
  // two had made it propose their leave, which its peers adopted (two healthy agents dropped).
  dropping_.emplace(name, std::chrono::steady_clock::now());
}

void DdsBus::settle_drops() {
  if (dropping_.empty()) return;
  auto present = [&](const std::string& name) {
    return peers_.seen(name) && !peers_.gone(name) && dropping_.count(name) == 0;
  };
  std::set<core::AgentId> going;
  for (const auto& [name, since] : dropping_) going.insert(agent_of(name));
  if (peers_.agents_present_except(going) == 0 && !present(participant_name(Role::leader)) &&
      !present(participant_name(Role::monitor))) {
    // A new participant, with new ports, hears them again if anything can, and the agent goes
    // on (or joins again, as after a pause). A truly cut-off agent hears no one with it either
    // and loses nothing by it; its next loss of everyone makes it anew again.
    dropping_.clear();
    reopen("every other participant's lease ran out at once while this process ran: it hears "
           "no one, most likely deaf itself");
    return;
  }
  const auto now = std::chrono::steady_clock::now();
  for (auto it = dropping_.begin(); it != dropping_.end();) {
    if (now - it->second < kDropGrace) {
      ++it;
      continue;
    }
    peers_.participant_left(it->first, agent_of(it->first), true);
    ++events_;
    it = dropping_.erase(it);
  }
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

bool DdsBus::may_iterate(core::AgentId a) const {
  return a < 0 || a >= limits_.agents ||
         may_iterate_[static_cast<std::size_t>(a)].load(std::memory_order_acquire);
}

void DdsBus::let_in(core::AgentId a) {
  if (a >= 0 && a < limits_.agents) {
    may_iterate_[static_cast<std::size_t>(a)].store(true, std::memory_order_release);
  }
}

void DdsBus::learn_admissions(const protocol::Pose& m) {
  // The runner learns of members from M(0), join requests (the role reader) and poses, any
  // agent's (a joiner takes its view from the newest pose it heard): so every pose counts,
  // its sender's id included, a stranger's too. What this keeps out is iterates from an id
  // that has sent nothing else (under --secure, an id without a certificate sends nothing).
  let_in(m.agent);
  for (std::size_t byte = 0; byte < m.view.size(); ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      if ((m.view[byte] >> bit) & 1u) let_in(static_cast<core::AgentId>(byte * 8 + bit));
    }
  }
  for (const protocol::ViewChange& c : m.changes) {
    if (c.join) let_in(c.agent);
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
  if (wedged()) {
    reopen(fmt::format("its DDS participant is wedged: Fast DDS's event thread made no progress "
                       "for {:.1f} s while this process ran (a deadlock of Fast DDS 2.9.1, "
                       "eProsima/Fast-DDS#6502); the old participant is left as it is",
                       wedged_for_.load(std::memory_order_acquire)),
           true);
  } else if (const double paused = paused_for_.exchange(0.0, std::memory_order_acq_rel);
             paused > 0) {
    reopen(fmt::format("this process was not scheduled for {:.1f} s, longer than its lease "
                       "({:.1f} s): its peers dropped it and would not hear it again as it is "
                       "(DDS Security handshakes, shared-memory ports)",
                       paused, lease_seconds_));
  }
  take_inbox();
  settle_drops();
}

bool DdsBus::holding() {
  if (!hold_until_) return false;
  const bool deleted = old_deleted_ != nullptr && old_deleted_->load(std::memory_order_acquire);
  if (!deleted && std::chrono::steady_clock::now() < *hold_until_) return true;
  hold_until_.reset();
  spdlog::info("writing again, through its new participant");
  return false;
}

namespace {
std::atomic<int> abandoned_count{0};
}  // namespace

int abandoned_participants() { return abandoned_count.load(std::memory_order_acquire); }

void DdsBus::abandon(std::unique_ptr<Impl> old) {
  old->abandoned_.store(true, std::memory_order_release);
  abandoned_count.fetch_add(1, std::memory_order_acq_rel);
  auto deleted = std::make_shared<std::atomic<bool>>(false);
  old_deleted_ = deleted;
  // Deleted after a while, on a thread of its own: if it was not truly wedged (its event
  // thread was only slow), it goes as any participant does, once the new one is known
  // (deleted at once, the peers that had not heard the new one yet would take this agent
  // for gone). If it is, the thread hangs there, and the process ends with _exit.
  const double wait = lease_seconds_ / 2.0;
  std::thread([impl = old.release(), deleted, wait] {
    std::this_thread::sleep_for(std::chrono::duration<double>(wait));
    impl->close();
    spdlog::info("the participant left after it was found wedged is deleted: it was not "
                 "deadlocked after all");
    abandoned_count.fetch_sub(1, std::memory_order_acq_rel);
    deleted->store(true, std::memory_order_release);
    // Never freed: what its listeners enqueued before may still be in the bus's inbox.
  }).detach();
}

void DdsBus::take_inbox() {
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

void DdsBus::keep_running() {
  if (wedged()) return;  // receive() makes it anew first
  const auto now = std::chrono::steady_clock::now();
  if (now - last_asserted_ < std::chrono::duration<double>(kRunningAssertEvery)) return;
  last_asserted_ = now;
  for (const char* topic : {kConsensusTopic, kLeaderTopic, kLeaderStateTopic}) {
    const auto it = impl_->writers_.find(topic);
    if (it != impl_->writers_.end()) it->second->assert_liveliness();
  }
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
  if (role_ == Role::agent) keep_to_resend(m.step, topic, m);
}

void DdsBus::place(core::Vec2 q) {
  if (role_ != Role::agent || !limits_.locality.enabled() || ring_.placed()) return;
  ring_.update(q);
  move_to_ring();
}

void DdsBus::move_to_ring() {
  impl_->move_tiles(ring_.writer_tile(), ring_.reader_tiles());
}

void DdsBus::publish(const protocol::Pose& m) {
  if (wedge_at_step_ >= 0 && m.step >= wedge_at_step_) {
    impl_->wedge_.store(true, std::memory_order_release);
    wedge_at_step_ = -1;
  }
  if (m.step > own_pose_step_.load(std::memory_order_relaxed)) {
    own_pose_step_.store(m.step, std::memory_order_release);  // before it is sent (flush)
  }
  if (role_ == Role::agent && limits_.locality.enabled()) {
    // Neighbour-only poses: into the tile, or to everyone (protocol/locality.hpp).
    const protocol::PoseRing::Change moved = ring_.update(m.q);
    if (moved.writer || moved.reader) {
      outbox_.emplace_back([this, moved, tile = ring_.writer_tile(), around = ring_.reader_tiles()] {
        impl_->move_tiles(moved.writer ? std::optional<protocol::Tile>(tile) : std::nullopt,
                          moved.reader ? std::optional<std::vector<protocol::Tile>>(around)
                                       : std::nullopt);
      });
    }
    const bool to_all = protocol::to_everyone(limits_.locality, m.step, last_pose_step_,
                                              !m.changes.empty() || !m.handovers.empty());
    last_pose_step_ = m.step;
    post(to_all ? kPoseBeacon : kPoseTopic, m, true);
  } else {
    post(kPoseTopic, m, true);
  }
  // And, every few steps, the poses since the last track, for the monitor (see PoseTrack).
  // A track holds consecutive steps: an agent that rejoins further on starts a new one.
  if (!track_.empty() && m.step != track_.back().step + 1) send_track();
  track_.push_back(m);
  if (m.step % std::max(1, limits_.track_every) == 0 || m.step >= limits_.steps - 1) send_track();
}
void DdsBus::publish(const protocol::Iterate& m) { post(kConsensusTopic, m, role_ == Role::agent); }

void DdsBus::send_track() {
  ++counters_.at(kTrackTopic).sent;
  const core::Step last = track_.back().step;
  keep_to_resend(last, kTrackTopic, track_);
  outbox_.emplace_back([this, track = std::move(track_)] { impl_->send(kTrackTopic, track); });
  track_.clear();
}

template <class Msg>
void DdsBus::keep_to_resend(core::Step step, const char* topic, const Msg& m) {
  while (!resend_.empty() && resend_.front().first < step - 1) resend_.pop_front();
  resend_.emplace_back(step, [this, topic, m] { impl_->send(topic, m); });
}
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
  config_yaml_ = scenario_yaml;
  ++counters_.at(kConfigTopic).sent;
  outbox_.emplace_back([this, c] { impl_->write(kConfigTopic, c); });
}

void DdsBus::flush() {
  // Never a call into a wedged participant: receive() makes it anew, and this writes through
  // the new one.
  if (wedged() || holding()) return;
  if (renew_) {
    if (!impl_->renew_endpoints()) return;  // the outbox is kept for the new participant
    renew_ = false;
  }
  std::vector<std::function<void()>> out;
  out.swap(outbox_);
  for (std::size_t i = 0; i < out.size(); ++i) {
    out[i]();
    if (!wedged()) continue;
    // A tile move hung (Impl::bounded): the new participant is moved where the ring is
    // (reopen), and an agent's samples are all in resend_. What else was to be written is
    // written through the new participant.
    if (role_ != Role::agent) {
      outbox_.insert(outbox_.begin(),
                     std::make_move_iterator(out.begin() + static_cast<std::ptrdiff_t>(i) + 1),
                     std::make_move_iterator(out.end()));
    }
    return;
  }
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

const protocol::Pose* DdsBus::pose_at_or_before(core::AgentId a, core::Step s) {
  return mailbox_.pose_at_or_before(a, s);
}
const protocol::RoleAnnouncement* DdsBus::join_request(core::AgentId a) {
  return mailbox_.join_request(a);
}

void DdsBus::release_before(core::Step step) { mailbox_.release_before(step); }

std::uint64_t DdsBus::filter_evaluations() const { return dds::filter_evaluations(); }

}  // namespace flockmap::dds
