#pragma once

#include <algorithm>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <tuple>
#include <utility>
#include <vector>

#include "flockmap/core/random.hpp"
#include "flockmap/protocol/bus.hpp"
#include "flockmap/protocol/locality.hpp"
#include "flockmap/protocol/mailbox.hpp"

namespace flockmap::sim {

/// Samples published on each topic of an in-memory hub (every delivery is to every reader
/// except leader commands, which go to their recipient only).
struct TopicCounts {
  /// pose_deliveries: poses that reached an agent's endpoint other than its sender's (with
  /// locality, the ones its tiles or a beacon brought; without, every pose to every agent).
  std::uint64_t pose_deliveries = 0, pose_rematched = 0;
  /// With locality: (iterate, recipient) pairs whose recipient's tiles did not read the
  /// sender's tile when it was sent; over DDS the recipient's reader would not have been
  /// matched with the writer (iterates go in the tiles as poses do). The hub hides them.
  std::uint64_t iterate_unmatched = 0;
  std::uint64_t pose = 0, iterate = 0, iterate_cells = 0, leader_command = 0, role = 0,
                leader_state = 0, measurement = 0, estimate = 0;
};

/// Sees every sample an endpoint publishes, before it is delivered (set_tap): for tests that
/// check what a genuine swarm sends, for instance against the bounds a receiver enforces.
class Tap {
 public:
  virtual ~Tap() = default;
  virtual void on(const protocol::Pose& /*m*/) {}
  virtual void on(const protocol::Iterate& /*m*/) {}
  virtual void on(const protocol::LeaderCommand& /*m*/) {}
  virtual void on(const protocol::RoleAnnouncement& /*m*/) {}
  virtual void on(const protocol::LeaderState& /*m*/) {}
  virtual void on(const protocol::MeasurementReport& /*m*/) {}
  virtual void on(const protocol::EstimateReport& /*m*/) {}
};

/// The reference transport: one process, every endpoint sees every broadcast sample at once;
/// leader commands reach their recipient only. Its failure detector is the owner's word:
/// set_down() marks an agent that stopped (killed or paused); every endpoint suspects it once
/// detect_passes() passes (tick()) have gone by, and no longer once it is up again.
///
/// Links between two endpoints (agents, or the observer: the leader and the monitor) can be
/// cut or delayed for a number of passes, in both directions at once. Such an endpoint must
/// be watch()ed before anything is published: it then reads its own copy of every sample, so
/// that what one endpoint has received can differ from what another has.
/// - A link cut one way (cut_one_way) holds and drops only what one end sends; only the
///   other end suspects it, and the one that still hears its peer does not: an asymmetric
///   radio link, or a reader matched late with one writer.
/// - A delayed link holds every sample `hold` passes and then delivers it, in order. Latency
///   is not silence: no one suspects anyone over it, unless a sample waits on it for
///   detect_passes() passes or more (a hold that long): then its receiver suspects its
///   sender until it has come, as over DDS a peer timeout fires on a peer that is only late
///   (endpoint_loop), and the peer answers again when its sample arrives.
/// - A cut link holds what is sent over it, as a reliable writer keeps what its reader has not
///   acknowledged. After detect_passes() passes the two ends suspect each other (only each
///   other: suspicion is per endpoint), and what was held, and whatever is sent while the cut
///   lasts, is dropped, as a writer drops a reader whose lease ran out. A cut that heals
///   before that is only a delay; one that heals after it delivers again from the heal on.
///   An endpoint still suspects an agent after the heal while it may need a sample of that
///   agent that was dropped (one of a step it has not released): it would wait for it for
///   ever. Over DDS the timeout does this (endpoint_loop: a peer that sent nothing we waited
///   for is declared lost); here the hub knows what it dropped.
class InMemoryHub {
 public:
  /// An endpoint's index for links: an agent id, or kObserver.
  static constexpr int kObserver = -1;

  /// Endpoints for agent ids 0 .. capacity-1.
  explicit InMemoryHub(int capacity);
  ~InMemoryHub();
  InMemoryHub(const InMemoryHub&) = delete;
  InMemoryHub& operator=(const InMemoryHub&) = delete;

  int capacity() const { return capacity_; }
  /// The endpoint of agent `id` (receives its own leader commands).
  protocol::Bus& agent(core::AgentId id);
  /// The endpoints of the leader and of the monitor (no leader commands). They stand at one
  /// place (kObserver, for links) and read the same samples; each releases for itself.
  protocol::Bus& leader();
  protocol::Bus& monitor();
  /// One that reads what the leader and the monitor read.
  protocol::Bus& observer() { return leader(); }

  /// The failure detector (see the class comment).
  void set_down(core::AgentId a, bool down);
  bool down(core::AgentId a) const;
  /// Ends a pass: delivers the held samples that are due, ends link faults. Returns how many
  /// samples it delivered (progress for the swarm).
  std::size_t tick();
  /// Whether every endpoint suspects `a` (it has been down long enough).
  bool suspected(core::AgentId a) const;
  /// Whether endpoint `e`, which has released the samples of steps before `needed_from`,
  /// suspects agent `a`: `a` is suspected, the link e-a has been cut for detect_passes()
  /// passes, or a sample of `a` of a step from `needed_from` on was dropped on its way to e.
  bool suspects(int e, core::AgentId a, core::Step needed_from = 0) const;
  void set_detect_passes(int passes) { detect_passes_ = passes; }
  int detect_passes() const { return detect_passes_; }
  /// Whether something will change by itself in a later pass: a stopped agent or a cut link
  /// not yet suspected, a held sample, a link fault still to end. The swarm waits for it.
  bool changes_pending() const;

  /// Gives endpoint `e` its own copy of every sample from now on (see the class comment).
  /// @pre nothing has been published yet.
  void watch(int e);
  /// Cuts the link between watched endpoints x and y for `passes` passes from now.
  void cut(int x, int y, long passes);
  /// Cuts only what watched endpoint `from` sends to watched endpoint `to`, for `passes`
  /// passes from now: after detect_passes() passes `to` suspects `from`, not the other way.
  void cut_one_way(int from, int to, long passes);
  /// Holds every sample between watched endpoints x and y `hold` passes, for `passes` passes
  /// from now (what is held then is still delivered, in order).
  void delay(int x, int y, int hold, long passes);
  /// Samples dropped on cut links so far.
  std::uint64_t dropped() const { return dropped_; }

  /// Drops samples of steps before `step` (when every endpoint is past them).
  void release_before(core::Step step);

  /// From now on published samples are held back and delivered by pump() in a random order
  /// (seeded), like a network that delays and reorders: results must not change.
  void enable_jitter(std::uint64_t seed);
  /// Delivers a random part (at least one) of the held-back samples; returns how many.
  std::size_t pump();
  std::size_t pending() const { return pending_.size(); }
  const TopicCounts& counts() const { return counts_; }
  /// Every sample published from now on is shown to `tap` first (nullptr: none).
  void set_tap(Tap* tap) { tap_ = tap; }

  /// Neighbour-only poses (protocol/locality.hpp): an agent's pose reaches the agents whose
  /// tiles are read around them, every agent at a beacon step or at its sender's first step
  /// after a (re)join, and the leader and the monitor always, as over DDS. A reader that comes
  /// to read a writer's tile (or a writer that moves into a reader's) gets the writer's last
  /// kPoseHistory poses, as a transient-local writer sends its history to a reader it newly
  /// matches. Without (the default) every pose goes to everyone.
  /// @pre nothing has been published yet.
  void set_locality(const protocol::LocalityPlan& plan);
  const protocol::LocalityPlan& locality() const { return locality_; }
  /// The agent's tiles (placed once it published a pose).
  const protocol::PoseRing& ring(core::AgentId a) const { return rings_.at(static_cast<std::size_t>(a)); }
  static constexpr std::size_t kPoseHistory = 16;  ///< as the DDS pose topic (dds/topics.hpp)

 private:
  class Endpoint;
  friend class Endpoint;

  // A sample in transit on a faulty link.
  struct Held {
    long sent = 0;  ///< pass it was sent in
    long due = 0;   ///< pass from which it may be delivered
    int from = 0, to = 0;
    core::Step step = 0;
    std::function<void()> put;
  };
  struct Link {
    long cut_since = -1;  ///< pass the cut began (-1: not cut)
    long cut_until = -1;
    int cut_from = -1;  ///< a one-way cut: the end whose samples it stops (-1: both ends')
    long delay_until = -1;  ///< pass the delay ends (-1: not delayed)
    int hold = 0;
    std::deque<Held> held;
  };

  static std::pair<int, int> link_key(int x, int y) { return {std::min(x, y), std::max(x, y)}; }
  Link* link(int x, int y);
  const Link* link(int x, int y) const;
  bool link_suspected(const Link& l) const;
  protocol::Mailbox& inbox(int e);
  void drop(int from, int to, core::Step step);

  int capacity_;
  std::vector<long> down_since_;  ///< per agent: the pass it went down, or -1
  long pass_ = 0;
  int detect_passes_ = 20;
  protocol::Mailbox shared_;  ///< what every endpoint that is not watched reads
  std::map<int, std::unique_ptr<protocol::Mailbox>> own_;  ///< watched endpoints' copies
  std::map<std::pair<int, int>, Link> links_;
  std::map<std::pair<int, int>, core::Step> lost_;  ///< (agent, to): latest step dropped
  std::uint64_t dropped_ = 0;
  bool published_ = false;
  std::map<core::AgentId, protocol::Mailbox> commands_;
  std::map<core::AgentId, std::unique_ptr<Endpoint>> agent_endpoints_;
  std::unique_ptr<Endpoint> leader_, monitor_;
  TopicCounts counts_;
  Tap* tap_ = nullptr;
  // Locality (set_locality): per agent its tiles, the step of its last pose and its writer's
  // history; for endpoints that are not watched, which poses of the shared box each has seen
  // and the latest of each writer it has seen.
  using PosePtr = std::shared_ptr<const protocol::Pose>;
  protocol::LocalityPlan locality_;
  std::vector<protocol::PoseRing> rings_;
  std::vector<core::Step> last_pose_step_;
  std::vector<std::deque<PosePtr>> history_;
  // The poses one agent's endpoint has been delivered, by writer and step; release keeps the
  // latest of each writer below the released step (as Mailbox does).
  struct SeenPoses {
    std::vector<std::map<core::Step, PosePtr>> by_writer;
    const protocol::Pose* pose(core::AgentId a, core::Step s) const;
    const protocol::Pose* latest(core::AgentId a) const;
    const protocol::Pose* at_or_before(core::AgentId a, core::Step s) const;
    void release_before(core::Step step);
  };
  std::vector<SeenPoses> seen_;  ///< per agent endpoint that is not watched
  void publish_local(core::AgentId from, const protocol::Pose& m);
  // With locality: an iterate's recipients that its sender's tile does not reach, hidden
  // from them (TopicCounts::iterate_unmatched), by sender, step and round.
  void note_iterate(core::AgentId from, const protocol::Iterate& m);
  bool hidden(const protocol::Iterate& m, core::AgentId reader) const;
  std::map<std::tuple<core::AgentId, core::Step, int>, std::vector<core::AgentId>> unmatched_;
  void deliver_pose(core::AgentId from, int to, const PosePtr& m);
  std::unique_ptr<core::Rng> jitter_;
  std::vector<std::function<void()>> pending_;

  // Into `box` at once, or (with jitter) later, by pump(); no copy on the direct path.
  template <class Msg>
  void put(protocol::Mailbox& box, const Msg& m) {
    if (!jitter_) {
      box.put(m);
    } else {
      pending_.emplace_back([&box, m] { box.put(m); });
    }
  }
  // From endpoint `from` over the link to `to`, into `box` (to's): at once if the link is
  // sound, held if it is delayed or newly cut, dropped if its cut is suspected.
  template <class Msg>
  void send(int from, int to, protocol::Mailbox& box, const Msg& m) {
    Link* l = from == to ? nullptr : link(from, to);
    if (l == nullptr || (l->cut_since < 0 && l->delay_until < 0 && l->held.empty()) ||
        (l->cut_since >= 0 && l->cut_from >= 0 && l->cut_from != from)) {
      put(box, m);
    } else if (l->cut_since >= 0 && link_suspected(*l)) {
      drop(from, to, m.step);
    } else {
      const long due = std::max(pass_ + (l->delay_until >= 0 ? l->hold : 0),
                                l->held.empty() ? 0 : l->held.back().due);
      l->held.push_back({pass_, due, from, to, m.step, [this, &box, m] { put(box, m); }});
    }
  }
  // Every broadcast sample: to the shared box, and to every watched endpoint over its link.
  template <class Msg>
  void broadcast(int from, const Msg& m) {
    published_ = true;
    put(shared_, m);
    for (auto& [e, box] : own_) send(from, e, *box, m);
  }
};

}  // namespace flockmap::sim
