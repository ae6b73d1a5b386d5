#include "flockmap/protocol/mailbox.hpp"

#include <algorithm>
#include <iterator>
#include <limits>

namespace flockmap::protocol {

namespace {
template <class T, class Same>
bool same_seq(const std::vector<T>& a, const std::vector<T>& b, Same same_item) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), same_item);
}
}  // namespace

bool same(const Pose& a, const Pose& b) {
  return a.agent == b.agent && a.step == b.step && a.q == b.q && a.p == b.p &&
         a.informed == b.informed && a.view == b.view && a.changes == b.changes &&
         a.handovers == b.handovers;
}
bool same(const Iterate& a, const Iterate& b) {
  return a.agent == b.agent && a.step == b.step && a.round == b.round && a.degree == b.degree &&
         a.neighbours == b.neighbours && a.sensing_range == b.sensing_range &&
         same_seq(a.cells, b.cells, [](const core::CellState& x, const core::CellState& y) {
           return x.cell == y.cell && x.x == y.x && x.y == y.y && x.variance == y.variance;
         });
}
bool same(const LeaderCommand& a, const LeaderCommand& b) {
  return a.recipient == b.recipient && a.step == b.step && a.q == b.q && a.p == b.p &&
         a.handovers == b.handovers;
}
bool same(const RoleAnnouncement& a, const RoleAnnouncement& b) {
  return a.agent == b.agent && a.step == b.step && a.join_at == b.join_at;
}
bool same(const LeaderState& a, const LeaderState& b) {
  return a.step == b.step && a.q == b.q && a.p == b.p && a.informed == b.informed &&
         a.progress == b.progress;
}
bool same(const MeasurementReport& a, const MeasurementReport& b) {
  return a.agent == b.agent && a.step == b.step &&
         same_seq(a.cells, b.cells, [](const core::Measurement& x, const core::Measurement& y) {
           return x.cell == y.cell && x.value == y.value && x.variance == y.variance;
         });
}
bool same(const EstimateReport& a, const EstimateReport& b) {
  return a.agent == b.agent && a.step == b.step &&
         same_seq(a.cells, b.cells, [](const core::CellEstimate& x, const core::CellEstimate& y) {
           return x.cell == y.cell && x.estimate == y.estimate && x.confidence == y.confidence;
         });
}

namespace {
// Erases the entries of a map keyed by (step, ...) or by step whose step is below `step`.
template <class Map, class Key>
void erase_below(Map& map, const Key& first_kept) {
  map.erase(map.begin(), map.lower_bound(first_kept));
}
}  // namespace

const Pose* Mailbox::pose_at_or_before(AgentId a, Step s) const {
  const auto it = by_agent_.upper_bound({a, s});
  if (it != by_agent_.begin() && std::prev(it)->first.first == a) return std::prev(it)->second;
  const Pose* floor = find(floor_, a);
  return floor != nullptr && floor->step <= s ? floor : nullptr;
}

void Mailbox::release_before(Step step) {
  constexpr AgentId kFirst = std::numeric_limits<AgentId>::min();
  // Each agent's latest pose among those released is kept (pose_at_or_before).
  std::map<AgentId, const Pose*> last_released;
  for (auto it = poses_.begin(); it != poses_.end() && it->first.first < step; ++it) {
    last_released[it->first.second] = &it->second;
    by_agent_.erase({it->first.second, it->first.first});
  }
  for (const auto& [agent, pose] : last_released) floor_.insert_or_assign(agent, *pose);
  erase_below(poses_, std::make_pair(step, kFirst));
  erase_below(iterates_, std::make_tuple(step, std::numeric_limits<std::int32_t>::min(), kFirst));
  erase_below(commands_, step);
  erase_below(roles_, std::make_pair(step, kFirst));
  erase_below(leader_states_, step);
  erase_below(measurements_, std::make_pair(step, kFirst));
  erase_below(estimates_, std::make_pair(step, kFirst));
}

}  // namespace flockmap::protocol
