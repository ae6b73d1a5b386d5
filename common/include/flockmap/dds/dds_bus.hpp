#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "flockmap/dds/convert.hpp"
#include "flockmap/dds/participant.hpp"
#include "flockmap/dds/peers.hpp"
#include "flockmap/protocol/bus.hpp"
#include "flockmap/protocol/mailbox.hpp"

namespace flockmap::dds {

/// Which process this is. Participant names carry it ("flockmap-agent-3", "flockmap-leader",
/// "flockmap-monitor"), and a sample is accepted only from the participant whose role and id
/// it claims.
enum class Role { agent, leader, monitor, tool };
std::string participant_name(Role role, core::AgentId id = 0);

/// Samples per topic as this process saw them.
struct TopicCounters {
  std::uint64_t sent = 0;
  std::uint64_t received = 0;    ///< delivered by the DataReader, before any check of ours
  std::uint64_t rejected = 0;    ///< malformed, from the wrong sender, or a duplicate
  std::uint64_t bytes_sent = 0;  ///< serialized size of what was sent (CDR, encapsulation included)
};

/// The lock-step protocol over Fast DDS: one participant per process, one topic per message
/// type (README's topic table), everything received taken into a Mailbox keyed by (step,
/// round, agent), so nothing depends on arrival order.
///
/// Threads: Fast DDS calls its listeners on its own threads. They only take each sample,
/// convert and check it (from_wire), and put it in an inbox (a queue under a mutex held for
/// a push); every participant event goes there too, in the order it came. Everything else
/// (the mailbox, who sent what, who is suspected, the counters) belongs to the thread that
/// owns the bus, which takes the inbox in with receive() or wait() (the role of a WaitSet):
/// no lock is held while it polls its runner, and no DDS thread ever waits for it. Every
/// member function but wake() is for the owner's thread only.
class DdsBus final : public protocol::Bus {
 public:
  /// @pre limits.agents > 0. Creates the participant, topics, readers and writers this role
  /// needs. Throws std::runtime_error if any of them cannot be created.
  DdsBus(const DdsOptions& options, Role role, core::AgentId id, const Limits& limits);
  ~DdsBus() override;
  DdsBus(const DdsBus&) = delete;
  DdsBus& operator=(const DdsBus&) = delete;

  void publish(const protocol::Pose& m) override;
  void publish(const protocol::Iterate& m) override;
  void publish(const protocol::LeaderCommand& m) override;
  void publish(const protocol::RoleAnnouncement& m) override;
  void publish(const protocol::LeaderState& m) override;
  void publish(const protocol::MeasurementReport& m) override;
  void publish(const protocol::EstimateReport& m) override;
  void publish_map(const wire::GlobalMap& m);
  /// Announces this process's resolved scenario (flockmap/config, transient-local).
  void publish_config(const std::string& scenario_yaml);
  /// The leader's announced scenario and protocol version, once it has come.
  const std::string* leader_scenario() const { return leader_config_ ? &leader_config_->first : nullptr; }
  std::uint32_t leader_version() const { return leader_config_ ? leader_config_->second : 0; }

  const protocol::Pose* pose(core::AgentId a, core::Step s) override;
  const protocol::Pose* latest_pose(core::AgentId a) override;
  const protocol::Pose* pose_at_or_before(core::AgentId a, core::Step s) override;
  const protocol::RoleAnnouncement* join_request(core::AgentId a) override;
  const protocol::Iterate* iterate(core::AgentId a, core::Step s, int round) override;
  const protocol::LeaderCommand* leader_command(core::Step s) override;
  bool role(core::AgentId a, core::Step s) override;
  const protocol::LeaderState* leader_state(core::Step s) override;
  const protocol::MeasurementReport* measurement(core::AgentId a, core::Step s) override;
  const protocol::EstimateReport* estimate(core::AgentId a, core::Step s) override;
  /// Lost (lease expired, left early, or timed out) and not heard from since.
  bool suspected(core::AgentId a) override;
  void release_before(core::Step step) override;
  /// Renews every reader and writer at the next flush().
  void renew() override;
  void admitted(core::AgentId a) override { peers_.pardon(a); }

  /// Writes what was published since the last flush, after every poll of the runner.
  void flush();

  /// Takes in everything received since the last call (samples, peers seen or gone).
  void receive();
  /// Counts everything that can unblock a runner (samples accepted, peers seen or lost).
  std::uint64_t events() const { return events_; }
  /// Takes in what arrives until events() differs from `seen` (something arrived or changed
  /// since the caller looked), wake() is called, or `timeout` passes.
  void wait(std::chrono::milliseconds timeout, std::uint64_t seen);
  /// Tells the bus that the runner cannot progress until each of `agents` has sent something
  /// (its waiting_for() after a poll that did not progress): wait() then wakes for samples of
  /// those agents only when the last of them has come. Empty: every sample wakes it.
  /// Whatever else can unblock a runner (a sample of the leader or the monitor, a peer seen
  /// or lost, wake()) always does.
  void await(const std::vector<core::AgentId>& agents);
  /// Wakes a wait(); from any thread (for instance a signal-watching one).
  void wake();

  /// Of `among`, the agents furthest behind: whose latest sample (pose step, consensus round)
  /// is the oldest. When a lock-step swarm stalls, everyone waits on someone; the ones that
  /// stopped sending first are the cause, the others are waiting too.
  std::vector<core::AgentId> laggards(const std::vector<core::AgentId>& among) const;
  /// With local waiting the agent furthest behind may be one this endpoint does not wait
  /// for (or no longer waits for: it gave up on it first): the agents it waits for are then
  /// most likely waiting on it. Such an agent (its participant alive, further behind than
  /// every one of `among`), or -1.
  core::AgentId behind_elsewhere(const std::vector<core::AgentId>& among) const {
    return peers_.behind_elsewhere(among);
  }

  /// Whether agent `a`'s process still runs, as its consensus writer's liveliness says
  /// (PeerTracker::running): an agent we wait for that runs is waiting itself, one that
  /// stopped is the one to drop.
  PeerTracker::Running running(core::AgentId a) const {
    return peers_.running(a, std::chrono::steady_clock::now());
  }
  /// Whether the leader's process still runs, as its writers' liveliness says: a leader that
  /// runs and sends nothing is waiting itself (on agents still being discovered, say).
  PeerTracker::Running leader_running() const { return running(PeerTracker::kLeader); }
  /// Asserts, at most every kRunningAssertEvery, that this process runs (the liveliness of its
  /// consensus writer, or the leader's writers): called by its loop whether it progresses or
  /// waits.
  void keep_running();

  /// Suspects agent `a` (a timeout decided it) until it is heard from again.
  void declare_lost(core::AgentId a, const std::string& reason);
  /// Every loss so far with the reason, in the order noticed (an agent that answered again and
  /// was lost again is listed twice).
  const std::vector<std::pair<core::AgentId, std::string>>& losses() const {
    return peers_.losses();
  }
  /// Agents that answered again after a loss (count of such returns).
  std::uint64_t returns() const { return peers_.returns(); }
  /// Whether the participant of this role has been seen, and whether it has gone since (and
  /// not come back).
  bool seen(Role r, core::AgentId id = 0) const;
  bool gone(Role r, core::AgentId id = 0) const;
  /// Agents whose participants have been discovered.
  int agents_seen() const { return peers_.agents_seen(); }
  /// An agent with neighbour-only poses: puts its pose and consensus endpoints in the tiles
  /// of `q`, where it will be at its first pose, before the start-up rather than at that
  /// pose (each move is announced to every participant by endpoint discovery again).
  void place(core::Vec2 q);
  /// Whether a pose or an iterate of agent `a` has come yet.
  bool heard_from(core::AgentId a) const { return peers_.heard_from(a); }
  /// See PeerTracker::others_answer.
  bool others_answer(const std::vector<core::AgentId>& except) const {
    return peers_.others_answer(except);
  }

  /// The latest step of the monitor's published map (-1: none yet). The leader reads the
  /// map from the start; an agent once it has called watch_map().
  core::Step monitor_step() const { return monitor_step_; }
  /// Whether the monitor's map of the run's last step has come.
  bool final_map_seen() const { return monitor_step_ >= limits_.steps - 1; }
  /// Reads the monitor's map from now on (an agent at the end of its run, see run_endpoint).
  void watch_map();

  const std::map<std::string, TopicCounters>& counters() const { return counters_; }
  std::uint64_t duplicates() const { return mailbox_.duplicates(); }
  /// Without --secure a name proves nothing: a second live participant with the name of a
  /// role (an agent's, the leader's, the monitor's; this process's own too) is an impostor or
  /// a process started twice. Such a name, with both participants, once the two have lived
  /// side by side for longer than a participant lease and a half (a dead one's lease runs
  /// out within that: a restarted process is no squatter); "" if there is none.
  std::string name_taken_twice() const;
  /// Samples refused because a different one with the same key was already held.
  std::uint64_t conflicts() const { return mailbox_.conflicts(); }
  /// How many times this process's writers evaluated a content filter (one per sample and
  /// filtering reader matched): what writer-side filtering costs the sender.
  std::uint64_t filter_evaluations() const;
  /// This agent's tiles (neighbour-only poses: Limits::locality), how often they moved.
  const protocol::PoseRing& tiles() const { return ring_; }
  /// How many times this process made its participant anew, after a pause or when it found
  /// itself deaf (reopen()).
  std::uint64_t reopens() const { return reopens_; }
  /// How many of those were because its participant was wedged: Fast DDS's event thread made
  /// no progress for wedged_after() while the process ran (watch_pauses).
  std::uint64_t wedges() const { return wedges_; }
  Role role() const { return role_; }
  core::AgentId id() const { return id_; }

 private:
  class Impl;
  friend class Impl;

  /// From a DDS thread: `delivery` runs on the owner's thread at its next receive().
  /// `agent`: whom it claims to come from (-1: no agent), for await().
  void enqueue(std::function<void()> delivery, core::AgentId agent);

  // Called by Impl on the owner's thread.
  void on_participant(const std::string& name, bool alive);
  void on_participant_left(const std::string& name, bool dropped);
  bool accept_sender(const std::string& topic, const std::string& sender,
                     const std::string& expected);
  void note_rejected(const std::string& topic, const std::string& why);
  /// A sample from `sender` (an agent id, or -1 for another participant) was accepted.
  void on_accepted(core::AgentId sender);
  template <class Msg>
  void post(const char* topic, const Msg& m, bool self_read);
  /// Keeps what an agent wrote at `step` (all it wrote in its last two steps), to be written
  /// again by a participant made anew (reopen()).
  template <class Msg>
  void keep_to_resend(core::Step step, const char* topic, const Msg& m);
  /// Sends the poses since the last track (track_) as one track.
  void send_track();
  /// Puts the tile endpoints where ring_ (placed) says: its writer tile and reader tiles.
  void move_to_ring();
  void add_map_reader();
  /// Creates the participant and every reader and writer of this role (the constructor;
  /// reopen()).
  void open();
  /// On the owner's thread, once the pause watch saw this process go unscheduled for longer
  /// than its lease: the participant and all in it made anew.
  /// `wedged`: the old participant is left as it is (abandon()), not deleted.
  void reopen(const std::string& why, bool wedged = false);
  /// A wedged participant: its listeners silenced, deleted later on a thread of its own (which
  /// hangs there if it is truly deadlocked: abandoned_participants()), never freed.
  void abandon(std::unique_ptr<Impl> old);
  /// From Fast DDS's event thread (Impl::Pulse): it runs.
  void event_pulse();
  /// Any thread: the watch found the participant wedged and the owner has not made it anew.
  bool wedged() const { return wedged_.load(std::memory_order_acquire); }
  /// How long the event thread may make no progress while the process runs before the
  /// participant counts as wedged: half the lease (at least 2 s), so that a new participant
  /// is discovered before the peers' lease of the old one runs out (then they do not drop
  /// this agent: NameBinding hands the name on).
  double wedged_after() const;
  /// After a wedge, until every peer has handed this process's name to the new participant
  /// (the old one's lease ran out there, or the old one was deleted): they would refuse what
  /// the new one writes meanwhile as from no one, so flush() writes nothing until then.
  bool holding();
  /// A thread that notes when the process was not scheduled (SIGSTOP, a frozen machine) for
  /// longer than its lease (paused_for_) and wakes the owner.
  void watch_pauses();
  /// Applies what the DDS threads enqueued (receive(), without the pause check).
  void take_inbox();
  /// Whether an iterate claiming to be from `a` may be used one day (may_iterate_); any
  /// thread. An id out of range is left to from_wire to refuse.
  bool may_iterate(core::AgentId a) const;
  /// From a pose: its sender, and the ids its view and its pending joins hold, are let in
  /// (may_iterate_). The owner's thread.
  void learn_admissions(const protocol::Pose& m);
  /// Lets `a` in (may_iterate_), if it is an agent id.
  void let_in(core::AgentId a);

  Role role_;
  core::AgentId id_;
  Limits limits_;
  double lease_seconds_;
  PeerTracker peers_;  ///< the failure detector
  /// Per agent id: whether this process may ever use its iterates. The listeners refuse,
  /// before converting it, an iterate of an id that is not in M(0) and that nothing read has
  /// let in (its own request to join or pose, or a view or a join in anyone's pose): the
  /// runner uses an iterate only from a member of its view of the step, and learns of members
  /// only from those, each applied here (take_inbox) before the runner sees it. Set on the
  /// owner's thread, never cleared. See learn_admissions().
  std::unique_ptr<std::atomic<bool>[]> may_iterate_;
  // The inbox: all that DDS threads touch.
  std::mutex inbox_mutex_;
  std::condition_variable arrived_;
  std::vector<std::function<void()>> inbox_;
  bool woken_ = false;
  std::vector<char> awaited_;  ///< per agent: its next sample is awaited (see await())
  int awaited_count_ = 0;
  // The owner's thread only, from here on.
  std::vector<std::function<void()>> taking_;  ///< the inbox being taken in
  std::uint64_t events_ = 0;
  core::Step monitor_step_ = -1;
  bool map_read_ = false;
  protocol::Mailbox mailbox_;
  protocol::PoseRing ring_{limits_.locality};  ///< this agent's tiles (Limits::locality)
  core::Step last_pose_step_ = -2;
  std::chrono::steady_clock::time_point last_asserted_{};  ///< keep_running()
  bool renew_ = false;
  std::optional<std::pair<std::string, std::uint32_t>> leader_config_;
  /// What publish_config announced: announced again by a participant made anew (reopen).
  std::optional<std::string> config_yaml_;
  std::map<std::string, TopicCounters> counters_;
  std::map<std::string, std::uint64_t> reject_reasons_logged_;
  std::vector<std::function<void()>> outbox_;
  std::deque<std::pair<core::Step, std::function<void()>>> resend_;  ///< keep_to_resend()
  std::vector<protocol::Pose> track_;  ///< own poses not yet sent in a track
  /// The step of this agent's latest pose (-1: none yet). An iterate names this agent only
  /// once its sender has this agent's pose of the iterate's step: one of a later step is
  /// forged, and is refused on the DDS thread, before it is converted or queued (a flood of
  /// them grew an agent without bound; refused only on the owner's thread, what queued up
  /// for it still grew the agent by 13% in 20 s). Written by the owner, read by DDS threads.
  std::atomic<core::Step> own_pose_step_{-1};
  DdsOptions options_;
  std::unique_ptr<Impl> impl_;
  /// The pause watch (watch_pauses): the longest pause it saw that the owner
  /// has not taken yet, in seconds (0: none); stopped by the destructor.
  std::atomic<double> paused_for_{0.0};
  /// An agent's peers whose lease ran out, not yet taken for lost (on_participant_left): if
  /// every other participant's runs out within kDropGrace, this one is most likely deaf, not
  /// they dead, and settle_drops() makes its participant anew instead.
  std::map<std::string, std::chrono::steady_clock::time_point> dropping_;
  static constexpr std::chrono::milliseconds kDropGrace{500};
  /// After each take of the inbox: the leases that ran out, as losses or as deafness.
  void settle_drops();
  std::mutex pause_mutex_;
  std::condition_variable pause_stop_;
  bool stopping_ = false;
  std::thread pause_watch_;
  std::uint64_t reopens_ = 0;
  std::uint64_t wedges_ = 0;
  /// How often Fast DDS's event thread has run the pulse (Impl::Pulse) since the current
  /// participant was made (0: not yet).
  std::atomic<std::uint64_t> pulses_{0};
  std::atomic<long> event_thread_{0};  ///< its thread id (Linux), from the pulse
  std::atomic<bool> wedged_{false};
  std::atomic<double> wedged_for_{0.0};  ///< how long the pulse had stopped, when it was found
  /// After a wedge: until when flush() holds the outbox (holding()), unless the abandoned
  /// participant was deleted before.
  std::optional<std::chrono::steady_clock::time_point> hold_until_;
  std::shared_ptr<std::atomic<bool>> old_deleted_;
  /// FLOCKMAP_TEST_WEDGE=ID:STEP: agent ID blocks its participant's event thread for good
  /// once it publishes its pose of STEP (-1: never).
  core::Step wedge_at_step_ = -1;
};

/// Participants abandoned wedged (DdsBus::abandon) whose deletion has not returned: the
/// process must end with _exit, since Fast DDS's static destructors would wait on them too.
int abandoned_participants();

}  // namespace flockmap::dds
