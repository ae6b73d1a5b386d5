#pragma once

#include <cstdint>
#include <map>
#include <tuple>
#include <utility>

#include "flockmap/protocol/messages.hpp"

namespace flockmap::protocol {

/// Whether two samples are the same, field by field (doubles compared as values; the wire
/// admits no NaN).
bool same(const Pose& a, const Pose& b);
bool same(const Iterate& a, const Iterate& b);
bool same(const LeaderCommand& a, const LeaderCommand& b);
bool same(const RoleAnnouncement& a, const RoleAnnouncement& b);
bool same(const LeaderState& a, const LeaderState& b);
bool same(const MeasurementReport& a, const MeasurementReport& b);
bool same(const EstimateReport& a, const EstimateReport& b);

/// Received samples, keyed so that lookups never depend on arrival order. A second sample
/// with the same key is refused (the first one stays) and counted: as a repeat if it is the
/// same, bit for bit (a writer's history delivered again to a renewed reader), as a conflict
/// if it differs (two senders, or a forgery: the first one wins, and the count says so).
class Mailbox {
 public:
  enum class Put { added, repeated, conflict };

  Mailbox() = default;
  // It points into itself (by_agent_): moved, never copied.
  Mailbox(const Mailbox&) = delete;
  Mailbox& operator=(const Mailbox&) = delete;
  Mailbox(Mailbox&&) = default;
  Mailbox& operator=(Mailbox&&) = default;

  Put put(const Pose& m) {
    if (const Put r = insert(poses_, std::make_pair(m.step, m.agent), m); r != Put::added) {
      return r;
    }
    by_agent_.emplace(std::make_pair(m.agent, m.step), &poses_.find({m.step, m.agent})->second);
    auto it = latest_.find(m.agent);
    if (it == latest_.end()) {
      latest_.emplace(m.agent, m);
    } else if (it->second.step < m.step) {
      it->second = m;
    }
    return Put::added;
  }
  Put put(const Iterate& m) {
    return insert(iterates_, std::make_tuple(m.step, m.round, m.agent), m);
  }
  Put put(const LeaderCommand& m) { return insert(commands_, m.step, m); }
  Put put(const RoleAnnouncement& m) {
    if (m.join_at >= 0) {
      // Only the latest request of each agent matters; they are never released by step.
      auto& r = join_requests_[m.agent];
      if (r.step > m.step && r.join_at >= 0) return Put::repeated;
      r = m;
      return Put::added;
    }
    return insert(roles_, std::make_pair(m.step, m.agent), m);
  }
  Put put(const LeaderState& m) { return insert(leader_states_, m.step, m); }
  Put put(const MeasurementReport& m) {
    return insert(measurements_, std::make_pair(m.step, m.agent), m);
  }
  Put put(const EstimateReport& m) {
    return insert(estimates_, std::make_pair(m.step, m.agent), m);
  }
  // The same, taking over the cells of a message the caller no longer needs.
  Put put(Iterate&& m) {
    const auto key = std::make_tuple(m.step, m.round, m.agent);
    return insert(iterates_, key, std::move(m));
  }
  Put put(MeasurementReport&& m) {
    const auto key = std::make_pair(m.step, m.agent);
    return insert(measurements_, key, std::move(m));
  }
  Put put(EstimateReport&& m) {
    const auto key = std::make_pair(m.step, m.agent);
    return insert(estimates_, key, std::move(m));
  }

  const Pose* pose(AgentId a, Step s) const { return find(poses_, std::make_pair(s, a)); }
  /// The pose of `a` with the highest step ever received (kept past release_before).
  const Pose* latest_pose(AgentId a) const { return find(latest_, a); }
  /// The pose of `a` with the highest step up to `s` received (the latest one released is
  /// kept past release_before), or nullptr.
  const Pose* pose_at_or_before(AgentId a, Step s) const;
  const Iterate* iterate(AgentId a, Step s, int round) const {
    return find(iterates_, std::make_tuple(s, static_cast<std::int32_t>(round), a));
  }
  const LeaderCommand* leader_command(Step s) const { return find(commands_, s); }
  bool role(AgentId a, Step s) const { return find(roles_, std::make_pair(s, a)) != nullptr; }
  const LeaderState* leader_state(Step s) const { return find(leader_states_, s); }
  /// The latest request of `a` to join (RoleAnnouncement::join_at >= 0), or nullptr.
  const RoleAnnouncement* join_request(AgentId a) const { return find(join_requests_, a); }
  const MeasurementReport* measurement(AgentId a, Step s) const {
    return find(measurements_, std::make_pair(s, a));
  }
  const EstimateReport* estimate(AgentId a, Step s) const {
    return find(estimates_, std::make_pair(s, a));
  }

  /// Drops every sample of a step before `step`.
  void release_before(Step step);

  /// Samples refused because one with the same key was already held: the same one again
  /// (duplicates), or a different one (conflicts).
  std::uint64_t duplicates() const { return duplicates_; }
  std::uint64_t conflicts() const { return conflicts_; }

 private:
  template <class Map, class Key, class Value>
  Put insert(Map& map, const Key& key, Value&& v) {
    // try_emplace leaves v untouched when the key is already held, so v can still be compared.
    const auto [held, added] = map.try_emplace(key, std::forward<Value>(v));
    if (added) return Put::added;
    if (same(held->second, v)) {
      ++duplicates_;
      return Put::repeated;
    }
    ++conflicts_;
    return Put::conflict;
  }
  template <class Map, class Key>
  static const typename Map::mapped_type* find(const Map& map, const Key& key) {
    const auto it = map.find(key);
    return it == map.end() ? nullptr : &it->second;
  }

  std::map<std::pair<Step, AgentId>, Pose> poses_;
  std::map<AgentId, Pose> latest_;
  std::map<std::pair<AgentId, Step>, const Pose*> by_agent_;  ///< into poses_
  std::map<AgentId, Pose> floor_;  ///< per agent, the latest pose released
  std::map<std::tuple<Step, std::int32_t, AgentId>, Iterate> iterates_;
  std::map<Step, LeaderCommand> commands_;
  std::map<std::pair<Step, AgentId>, RoleAnnouncement> roles_;
  std::map<Step, LeaderState> leader_states_;
  std::map<AgentId, RoleAnnouncement> join_requests_;
  std::map<std::pair<Step, AgentId>, MeasurementReport> measurements_;
  std::map<std::pair<Step, AgentId>, EstimateReport> estimates_;
  std::uint64_t duplicates_ = 0;
  std::uint64_t conflicts_ = 0;
};

}  // namespace flockmap::protocol
