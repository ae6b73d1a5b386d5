#include "flockmap/sim/in_memory_bus.hpp"

#include <stdexcept>
#include <string>
#include <utility>

namespace flockmap::sim {

class InMemoryHub::Endpoint final : public protocol::Bus {
 public:
  Endpoint(InMemoryHub& hub, std::optional<core::AgentId> self) : hub_(hub), self_(self) {}

  void publish(const protocol::Pose& m) override {
    ++hub_.counts_.pose;
    hub_.deliver(hub_.shared_, m);
  }
  void publish(const protocol::Iterate& m) override {
    ++hub_.counts_.iterate;
    hub_.counts_.iterate_cells += m.cells.size();
    hub_.deliver(hub_.shared_, m);
  }
  void publish(const protocol::LeaderCommand& m) override {
    ++hub_.counts_.leader_command;
    const auto it = hub_.commands_.find(m.recipient);
    if (it != hub_.commands_.end()) {
      protocol::Mailbox* box = &it->second;
      hub_.deliver(*box, m);
    }
  }
  void publish(const protocol::RoleAnnouncement& m) override {
    ++hub_.counts_.role;
    hub_.deliver(hub_.shared_, m);
  }
  void publish(const protocol::LeaderState& m) override {
    ++hub_.counts_.leader_state;
    hub_.deliver(hub_.shared_, m);
  }
  void publish(const protocol::MeasurementReport& m) override {
    ++hub_.counts_.measurement;
    hub_.deliver(hub_.shared_, m);
  }
  void publish(const protocol::EstimateReport& m) override {
    ++hub_.counts_.estimate;
    hub_.deliver(hub_.shared_, m);
  }

  const protocol::Pose* pose(core::AgentId a, core::Step s) override {
    return hub_.shared_.pose(a, s);
  }
  const protocol::Pose* latest_pose(core::AgentId a) override { return hub_.shared_.latest_pose(a); }
  const protocol::Iterate* iterate(core::AgentId a, core::Step s, int round) override {
    return hub_.shared_.iterate(a, s, round);
  }
  const protocol::LeaderCommand* leader_command(core::Step s) override {
    if (!self_) return nullptr;
    return hub_.commands_.at(*self_).leader_command(s);
  }
  bool role(core::AgentId a, core::Step s) override { return hub_.shared_.role(a, s); }
  const protocol::LeaderState* leader_state(core::Step s) override {
    return hub_.shared_.leader_state(s);
  }
  const protocol::RoleAnnouncement* join_request(core::AgentId a) override {
    return hub_.shared_.join_request(a);
  }
  const protocol::MeasurementReport* measurement(core::AgentId a, core::Step s) override {
    return hub_.shared_.measurement(a, s);
  }
  const protocol::EstimateReport* estimate(core::AgentId a, core::Step s) override {
    return hub_.shared_.estimate(a, s);
  }
  bool suspected(core::AgentId a) override { return hub_.suspected(a); }
  void release_before(core::Step /*step*/) override {}  // the hub releases for everyone

 private:
  InMemoryHub& hub_;
  std::optional<core::AgentId> self_;
};

InMemoryHub::InMemoryHub(int capacity)
    : capacity_(capacity), down_since_(static_cast<std::size_t>(capacity), -1) {
  for (core::AgentId id = 0; id < capacity_; ++id) {
    commands_[id];
    agent_endpoints_[id] = std::make_unique<Endpoint>(*this, id);
  }
  observer_ = std::make_unique<Endpoint>(*this, std::nullopt);
}

InMemoryHub::~InMemoryHub() = default;

protocol::Bus& InMemoryHub::agent(core::AgentId id) {
  const auto it = agent_endpoints_.find(id);
  if (it == agent_endpoints_.end()) {
    throw std::out_of_range("no agent " + std::to_string(id) + " on this hub");
  }
  return *it->second;
}

protocol::Bus& InMemoryHub::observer() { return *observer_; }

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

bool InMemoryHub::detection_pending() const {
  for (const long since : down_since_) {
    if (since >= 0 && pass_ - since <= detect_passes_) return true;  // seen next pass
  }
  return false;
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

void InMemoryHub::release_before(core::Step step) {
  shared_.release_before(step);
  for (auto& [id, box] : commands_) box.release_before(step);
}

}  // namespace flockmap::sim
