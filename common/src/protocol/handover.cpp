#include "flockmap/protocol/handover.hpp"

#include <algorithm>

namespace flockmap::protocol {

int Handovers::learn(const std::vector<Handover>& hs, Step now, AgentId self) {
  int added = 0;
  for (const Handover& h : hs) {
    if (!all_.insert(h).second) continue;
    ++added;
    if (h.at <= applied_through_ || h.at < now) overdue_.push_back(h);  // at the next step
    // Late if its step has gone by: heard at the command phase of its step is in time (the
    // agent taking the role found the leader's command of that step).
    if (h.at < now && self >= 0 && (h.from == self || h.to == self)) ++late_;
  }
  return added;
}

std::vector<Handover> Handovers::pending(Step s) const {
  return {all_.lower_bound(Handover{-1, -1, s + 1}), all_.end()};
}

bool Handovers::giving(AgentId a, Step s) const {
  const auto p = pending(s);
  return std::any_of(p.begin(), p.end(), [a](const Handover& h) { return h.from == a; });
}

std::vector<AgentId> Handovers::taking(Step s) const {
  std::vector<AgentId> out;
  for (const Handover& h : pending(s)) {
    if (h.to >= 0) out.push_back(h.to);
  }
  return out;
}

std::vector<AgentId> Handovers::roles_at(std::vector<AgentId> informed, Step after, Step s) const {
  for (auto it = all_.lower_bound(Handover{-1, -1, after + 1}); it != all_.end() && it->at <= s;
       ++it) {
    informed.erase(std::remove(informed.begin(), informed.end(), it->from), informed.end());
    if (it->to >= 0 && std::find(informed.begin(), informed.end(), it->to) == informed.end()) {
      informed.push_back(it->to);
    }
  }
  std::sort(informed.begin(), informed.end());
  return informed;
}

std::vector<Handover> Handovers::due(Step t) {
  std::vector<Handover> out;
  out.swap(overdue_);
  for (auto it = all_.lower_bound(Handover{-1, -1, applied_through_ + 1});
       it != all_.end() && it->at <= t; ++it) {
    if (std::find(out.begin(), out.end(), *it) == out.end()) out.push_back(*it);
  }
  applied_through_ = std::max(applied_through_, t);
  return out;
}

void Handovers::clear() {
  all_.clear();
  overdue_.clear();
  applied_through_ = -1;
}

}  // namespace flockmap::protocol
