#include "flockmap/sim/in_memory_bus.hpp"

#include <algorithm>
#include <iterator>
#include <stdexcept>
#include <string>
#include <utility>

namespace flockmap::sim {

class InMemoryHub::Endpoint final : public protocol::Bus {
 public:
  Endpoint(InMemoryHub& hub, std::optional<core::AgentId> self)
      : hub_(hub), self_(self), index_(self ? *self : kObserver) {}

  void publish(const protocol::Pose& m) override {
    if (hub_.tap_ != nullptr) hub_.tap_->on(m);
    ++hub_.counts_.pose;
    if (hub_.locality_.enabled() && self_) {
      hub_.publish_local(*self_, m);
      return;
    }
    hub_.counts_.pose_deliveries += static_cast<std::uint64_t>(hub_.capacity_ - 1);
    hub_.broadcast(index_, m);
  }
  void publish(const protocol::Iterate& m) override {
    if (hub_.tap_ != nullptr) hub_.tap_->on(m);
    ++hub_.counts_.iterate;
    hub_.counts_.iterate_cells += m.cells.size();
    if (hub_.locality_.enabled() && self_) hub_.note_iterate(*self_, m);
    hub_.broadcast(index_, m);
  }
  void publish(const protocol::LeaderCommand& m) override {
    if (hub_.tap_ != nullptr) hub_.tap_->on(m);
    ++hub_.counts_.leader_command;
    hub_.published_ = true;
    const auto it = hub_.commands_.find(m.recipient);
    if (it != hub_.commands_.end()) hub_.send(index_, m.recipient, it->second, m);
  }
  void publish(const protocol::RoleAnnouncement& m) override {
    if (hub_.tap_ != nullptr) hub_.tap_->on(m);
    ++hub_.counts_.role;
    hub_.broadcast(index_, m);
  }
  void publish(const protocol::LeaderState& m) override {
    if (hub_.tap_ != nullptr) hub_.tap_->on(m);
    ++hub_.counts_.leader_state;
    hub_.broadcast(index_, m);
  }
  void publish(const protocol::MeasurementReport& m) override {
    if (hub_.tap_ != nullptr) hub_.tap_->on(m);
    ++hub_.counts_.measurement;
    hub_.broadcast(index_, m);
  }
  void publish(const protocol::EstimateReport& m) override {
    if (hub_.tap_ != nullptr) hub_.tap_->on(m);
    ++hub_.counts_.estimate;
    hub_.broadcast(index_, m);
  }

  // With locality, an endpoint that reads the shared box sees only the poses delivered to it.
  const protocol::Pose* pose(core::AgentId a, core::Step s) override {
    return filtered() ? seen().pose(a, s) : box().pose(a, s);
  }
  const protocol::Pose* latest_pose(core::AgentId a) override {
    return filtered() ? seen().latest(a) : box().latest_pose(a);
  }
  const protocol::Pose* pose_at_or_before(core::AgentId a, core::Step s) override {
    return filtered() ? seen().at_or_before(a, s) : box().pose_at_or_before(a, s);
  }
  // An iterate reaches only the agents it names (its sender's neighbours of the step, and
  // those it leaves out), as over DDS, where a writer-side filter never sends it to anyone
  // else; with locality, only those whose tiles read its sender's.
  const protocol::Iterate* iterate(core::AgentId a, core::Step s, int round) override {
    const protocol::Iterate* it = box().iterate(a, s, round);
    if (it == nullptr || !self_) return it;
    if ((std::binary_search(it->neighbours.begin(), it->neighbours.end(), *self_) ||
         std::binary_search(it->without.begin(), it->without.end(), *self_)) &&
        !hub_.hidden(*it, *self_)) {
      return it;
    }
    return nullptr;
  }
  const protocol::LeaderCommand* leader_command(core::Step s) override {
    if (!self_) return nullptr;
    return hub_.commands_.at(*self_).leader_command(s);
  }
  bool role(core::AgentId a, core::Step s) override { return box().role(a, s); }
  const protocol::LeaderState* leader_state(core::Step s) override { return box().leader_state(s); }
  const protocol::RoleAnnouncement* join_request(core::AgentId a) override {
    return box().join_request(a);
  }
  const protocol::MeasurementReport* measurement(core::AgentId a, core::Step s) override {
    return box().measurement(a, s);
  }
  const protocol::EstimateReport* estimate(core::AgentId a, core::Step s) override {
    return box().estimate(a, s);
  }
  bool suspected(core::AgentId a) override { return hub_.suspects(index_, a, released_); }
  // The hub releases the samples for everyone; what this endpoint no longer needs decides
  // which dropped samples it may still wait for (InMemoryHub::suspects).
  void release_before(core::Step step) override { released_ = std::max(released_, step); }

 private:
  protocol::Mailbox& box() { return hub_.inbox(index_); }
  bool filtered() const {
    return hub_.locality_.enabled() && self_ && hub_.own_.count(index_) == 0;
  }
  const SeenPoses& seen() const { return hub_.seen_[static_cast<std::size_t>(*self_)]; }

  InMemoryHub& hub_;
  std::optional<core::AgentId> self_;
  int index_;  ///< for links: self, or kObserver
  core::Step released_ = 0;
};

InMemoryHub::InMemoryHub(int capacity)
    : capacity_(capacity), down_since_(static_cast<std::size_t>(capacity), -1) {
  for (core::AgentId id = 0; id < capacity_; ++id) {
    commands_[id];
    agent_endpoints_[id] = std::make_unique<Endpoint>(*this, id);
  }
  leader_ = std::make_unique<Endpoint>(*this, std::nullopt);
  monitor_ = std::make_unique<Endpoint>(*this, std::nullopt);
}

InMemoryHub::~InMemoryHub() = default;

protocol::Bus& InMemoryHub::agent(core::AgentId id) {
  const auto it = agent_endpoints_.find(id);
  if (it == agent_endpoints_.end()) {
    throw std::out_of_range("no agent " + std::to_string(id) + " on this hub");
  }
  return *it->second;
}

protocol::Bus& InMemoryHub::leader() { return *leader_; }

protocol::Bus& InMemoryHub::monitor() { return *monitor_; }

void InMemoryHub::set_down(core::AgentId a, bool down) {
  auto& since = down_since_.at(static_cast<std::size_t>(a));
  if (down && since < 0) since = pass_;
  if (!down) since = -1;
}

bool InMemoryHub::down(core::AgentId a) const {
  return down_since_.at(static_cast<std::size_t>(a)) >= 0;
}

bool InMemoryHub::suspected(core::AgentId a) const {
  if (a < 0 || a >= capacity_) return false;
  const long since = down_since_[static_cast<std::size_t>(a)];
  return since >= 0 && pass_ - since >= detect_passes_;
}

bool InMemoryHub::suspects(int e, core::AgentId a, core::Step needed_from) const {
  if (suspected(a)) return true;
  const Link* l = e == a ? nullptr : link(e, a);
  if (l != nullptr && l->cut_since >= 0 && link_suspected(*l) &&
      (l->cut_from < 0 || l->cut_from == a)) {
    return true;
  }
  // A sample of a's on its way to e that has waited as long as the detector: e timed out
  // on a peer that is only late (a held sample comes in order, so the oldest tells).
  if (l != nullptr && l->cut_since < 0) {
    for (const Held& h : l->held) {
      if (h.from == a && h.to == e) {
        if (pass_ - h.sent >= detect_passes_) return true;
        break;
      }
    }
  }
  const auto lost = lost_.find({a, e});
  return lost != lost_.end() && lost->second >= needed_from;
}

void InMemoryHub::drop(int from, int to, core::Step step) {
  ++dropped_;
  if (from == kObserver) return;  // no one suspects the leader (see LeaderRunner)
  auto [it, fresh] = lost_.emplace(std::make_pair(from, to), step);
  if (!fresh) it->second = std::max(it->second, step);
}

bool InMemoryHub::link_suspected(const Link& l) const {
  return pass_ - l.cut_since >= detect_passes_;
}

bool InMemoryHub::changes_pending() const {
  for (const long since : down_since_) {
    if (since >= 0 && pass_ - since <= detect_passes_) return true;  // seen next pass
  }
  for (const auto& [key, l] : links_) {
    if (l.cut_since >= 0 || l.delay_until >= 0 || !l.held.empty()) return true;
  }
  return false;
}

InMemoryHub::Link* InMemoryHub::link(int x, int y) {
  const auto it = links_.find(link_key(x, y));
  return it == links_.end() ? nullptr : &it->second;
}

const InMemoryHub::Link* InMemoryHub::link(int x, int y) const {
  const auto it = links_.find(link_key(x, y));
  return it == links_.end() ? nullptr : &it->second;
}

protocol::Mailbox& InMemoryHub::inbox(int e) {
  const auto it = own_.find(e);
  return it == own_.end() ? shared_ : *it->second;
}

void InMemoryHub::watch(int e) {
  if (e != kObserver && (e < 0 || e >= capacity_)) {
    throw std::out_of_range("no endpoint " + std::to_string(e) + " on this hub");
  }
  if (published_) throw std::logic_error("watch() after samples were published");
  if (own_.count(e) == 0) own_[e] = std::make_unique<protocol::Mailbox>();
}

void InMemoryHub::cut(int x, int y, long passes) {
  if (own_.count(x) == 0 || own_.count(y) == 0 || x == y) {
    throw std::logic_error("cut(): the link's ends must be two watched endpoints");
  }
  Link& l = links_[link_key(x, y)];
  l.cut_since = pass_;
  l.cut_until = pass_ + passes;
  l.cut_from = -1;
}

void InMemoryHub::cut_one_way(int from, int to, long passes) {
  cut(from, to, passes);
  links_[link_key(from, to)].cut_from = from;
}

void InMemoryHub::delay(int x, int y, int hold, long passes) {
  if (own_.count(x) == 0 || own_.count(y) == 0 || x == y) {
    throw std::logic_error("delay(): the link's ends must be two watched endpoints");
  }
  Link& l = links_[link_key(x, y)];
  l.hold = hold;
  l.delay_until = pass_ + passes;
}

std::size_t InMemoryHub::tick() {
  ++pass_;
  std::size_t delivered = 0;
  for (auto& [key, l] : links_) {
    if (l.cut_since >= 0 && link_suspected(l)) {
      // The writers gave up on their readers: what was in transit is lost.
      for (const Held& h : l.held) drop(h.from, h.to, h.step);
      l.held.clear();
    }
    if (l.cut_since >= 0 && pass_ >= l.cut_until) l.cut_since = l.cut_until = l.cut_from = -1;
    if (l.delay_until >= 0 && pass_ >= l.delay_until) l.delay_until = -1;
    if (l.cut_since >= 0) continue;
    while (!l.held.empty() && l.held.front().due <= pass_) {
      l.held.front().put();
      l.held.pop_front();
      ++delivered;
    }
  }
  return delivered;
}

void InMemoryHub::enable_jitter(std::uint64_t seed) { jitter_ = std::make_unique<core::Rng>(seed); }

std::size_t InMemoryHub::pump() {
  if (pending_.empty()) return 0;
  // Shuffle, then deliver a random-sized prefix (at least one sample).
  for (std::size_t i = pending_.size() - 1; i > 0; --i) {
    std::swap(pending_[i], pending_[jitter_->next_u64() % (i + 1)]);
  }
  const std::size_t n = 1 + jitter_->next_u64() % pending_.size();
  for (std::size_t i = 0; i < n; ++i) pending_[i]();
  pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(n));
  return n;
}

void InMemoryHub::set_locality(const protocol::LocalityPlan& plan) {
  if (published_) throw std::logic_error("set_locality() after samples were published");
  locality_ = plan;
  const auto n = static_cast<std::size_t>(capacity_);
  rings_.assign(n, protocol::PoseRing(plan));
  last_pose_step_.assign(n, -2);
  history_.assign(n, {});
  seen_.assign(n, SeenPoses{std::vector<std::map<core::Step, PosePtr>>(n)});
}

void InMemoryHub::publish_local(core::AgentId from, const protocol::Pose& m) {
  published_ = true;
  const auto f = static_cast<std::size_t>(from);
  protocol::PoseRing& ring = rings_[f];
  const protocol::PoseRing before = ring;
  const protocol::PoseRing::Change change = ring.update(m.q);
  // Matches gained by the move: the writer's history goes to each new reader (transient
  // local), before the new pose.
  auto rematch = [&](core::AgentId writer, core::AgentId reader) {
    for (const PosePtr& h : history_[static_cast<std::size_t>(writer)]) {
      ++counts_.pose_rematched;
      deliver_pose(writer, reader, h);
    }
  };
  for (core::AgentId e = 0; e < capacity_; ++e) {
    const protocol::PoseRing& other = rings_[static_cast<std::size_t>(e)];
    if (e == from || !other.placed()) continue;
    if (change.reader && ring.reads(other.writer_tile()) &&
        !(before.placed() && before.reads(other.writer_tile()))) {
      rematch(e, from);
    }
    if (change.writer && other.reads(ring.writer_tile()) &&
        !(before.placed() && other.reads(before.writer_tile()))) {
      rematch(from, e);
    }
  }
  const auto pose = std::make_shared<const protocol::Pose>(m);
  auto& history = history_[f];
  history.push_back(pose);
  if (history.size() > kPoseHistory) history.pop_front();
  const bool to_all = protocol::to_everyone(locality_, m.step, last_pose_step_[f],
                                            !m.changes.empty() || !m.handovers.empty());
  last_pose_step_[f] = m.step;
  deliver_pose(from, kObserver, pose);
  for (core::AgentId e = 0; e < capacity_; ++e) {
    const protocol::PoseRing& other = rings_[static_cast<std::size_t>(e)];
    if (e == from || to_all || (other.placed() && other.reads(ring.writer_tile()))) {
      if (e != from) ++counts_.pose_deliveries;
      deliver_pose(from, e, pose);
    }
  }
}

void InMemoryHub::note_iterate(core::AgentId from, const protocol::Iterate& m) {
  const protocol::PoseRing& ring = rings_[static_cast<std::size_t>(from)];
  for (const auto* named : {&m.neighbours, &m.without}) {
    for (const core::AgentId e : *named) {
      if (e < 0 || e >= capacity_ || e == from) continue;
      const protocol::PoseRing& other = rings_[static_cast<std::size_t>(e)];
      if (ring.placed() && other.placed() && other.reads(ring.writer_tile())) continue;
      ++counts_.iterate_unmatched;
      unmatched_[{from, m.step, m.round}].push_back(e);
    }
  }
}

bool InMemoryHub::hidden(const protocol::Iterate& m, core::AgentId reader) const {
  if (unmatched_.empty()) return false;
  const auto it = unmatched_.find({m.agent, m.step, m.round});
  return it != unmatched_.end() &&
         std::find(it->second.begin(), it->second.end(), reader) != it->second.end();
}

void InMemoryHub::deliver_pose(core::AgentId from, int to, const PosePtr& m) {
  if (const auto own = own_.find(to); own != own_.end()) {
    send(from, to, *own->second, *m);
    return;
  }
  auto mark = [this, to, m] {
    if (shared_.pose(m->agent, m->step) == nullptr) shared_.put(*m);
    if (to == kObserver) return;
    auto& by_step = seen_[static_cast<std::size_t>(to)].by_writer[static_cast<std::size_t>(m->agent)];
    by_step.emplace(m->step, m);
  };
  if (!jitter_) {
    mark();
  } else {
    pending_.emplace_back(std::move(mark));
  }
}

const protocol::Pose* InMemoryHub::SeenPoses::pose(core::AgentId a, core::Step s) const {
  if (a < 0 || static_cast<std::size_t>(a) >= by_writer.size()) return nullptr;
  const auto& by_step = by_writer[static_cast<std::size_t>(a)];
  const auto it = by_step.find(s);
  return it == by_step.end() ? nullptr : it->second.get();
}

const protocol::Pose* InMemoryHub::SeenPoses::latest(core::AgentId a) const {
  if (a < 0 || static_cast<std::size_t>(a) >= by_writer.size()) return nullptr;
  const auto& by_step = by_writer[static_cast<std::size_t>(a)];
  return by_step.empty() ? nullptr : by_step.rbegin()->second.get();
}

const protocol::Pose* InMemoryHub::SeenPoses::at_or_before(core::AgentId a, core::Step s) const {
  if (a < 0 || static_cast<std::size_t>(a) >= by_writer.size()) return nullptr;
  const auto& by_step = by_writer[static_cast<std::size_t>(a)];
  const auto it = by_step.upper_bound(s);
  return it == by_step.begin() ? nullptr : std::prev(it)->second.get();
}

void InMemoryHub::SeenPoses::release_before(core::Step step) {
  for (auto& by_step : by_writer) {
    auto end = by_step.lower_bound(step);
    if (end != by_step.begin()) by_step.erase(by_step.begin(), std::prev(end));
  }
}

void InMemoryHub::release_before(core::Step step) {
  for (SeenPoses& seen : seen_) seen.release_before(step);
  shared_.release_before(step);
  for (auto& [e, box] : own_) box->release_before(step);
  for (auto& [id, box] : commands_) box.release_before(step);
}

}  // namespace flockmap::sim
