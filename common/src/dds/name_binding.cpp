#include "name_binding.hpp"

#include <cstring>
#include <sstream>

namespace flockmap::dds::detail {

void NameBinding::bind_self(const std::string& name, const Prefix& p) {
  prefix_of_name_[name] = p;
  self_ = name;
}

bool NameBinding::discovered(const std::string& name, const Prefix& p, core::AgentId agent,
                             Clock::time_point now) {
  if (prefix_of_name_.emplace(name, p).second) {
    sender_of_prefix_[p] = Sender{name, agent};
    return true;
  }
  if (prefix_of_name_.at(name) == p) return true;  // discovered again
  const auto c = claimant_of_name_.find(name);
  if (c == claimant_of_name_.end() || c->second != p) claimant_since_[name] = now;
  claimant_of_name_[name] = p;
  return false;
}

std::string NameBinding::taken_twice(Clock::time_point now, Clock::duration grace,
                                     const std::function<bool(const std::string&)>& binds) const {
  for (const auto& [name, claimant] : claimant_of_name_) {
    if (!binds(name)) continue;
    const auto since = claimant_since_.find(name);
    if (since == claimant_since_.end() || now - since->second <= grace) continue;
    std::ostringstream out;
    out << name << " (participants " << prefix_of_name_.at(name)
        << (name == self_ ? ", this process," : "") << " and " << claimant << ")";
    return out.str();
  }
  return "";
}

NameBinding::Left NameBinding::left(const std::string& name, const Prefix& p,
                                    core::AgentId agent) {
  Left out;
  const auto it = prefix_of_name_.find(name);
  if (it == prefix_of_name_.end() || it->second != p) {
    const auto c = claimant_of_name_.find(name);
    if (c != claimant_of_name_.end() && c->second == p) {
      claimant_of_name_.erase(c);
      claimant_since_.erase(name);
    }
    return out;
  }
  out.bound = true;
  prefix_of_name_.erase(it);
  sender_of_prefix_.erase(p);
  const auto next = claimant_of_name_.find(name);
  if (next != claimant_of_name_.end()) {
    prefix_of_name_[name] = next->second;
    sender_of_prefix_[next->second] = Sender{name, agent};
    out.same_process = std::memcmp(next->second.value, p.value, 8) == 0;
    claimant_of_name_.erase(next);
    claimant_since_.erase(name);
    out.taken_over = true;
  }
  return out;
}

const Sender& NameBinding::sender_of(const Prefix& p) const {
  static const Sender unknown;
  const auto it = sender_of_prefix_.find(p);
  return it == sender_of_prefix_.end() ? unknown : it->second;
}

}  // namespace flockmap::dds::detail
