#include "name_binding.hpp"

namespace flockmap::dds::detail {

bool NameBinding::discovered(const std::string& name, const Prefix& p, core::AgentId agent) {
  if (prefix_of_name_.emplace(name, p).second) {
    sender_of_prefix_[p] = Sender{name, agent};
    return true;
  }
  if (prefix_of_name_.at(name) == p) return true;  // discovered again
  claimant_of_name_[name] = p;
  return false;
}

NameBinding::Left NameBinding::left(const std::string& name, const Prefix& p,
                                    core::AgentId agent) {
  Left out;
  const auto it = prefix_of_name_.find(name);
  if (it == prefix_of_name_.end() || it->second != p) {
    const auto c = claimant_of_name_.find(name);
    if (c != claimant_of_name_.end() && c->second == p) claimant_of_name_.erase(c);
    return out;
  }
  out.bound = true;
  prefix_of_name_.erase(it);
  sender_of_prefix_.erase(p);
  const auto next = claimant_of_name_.find(name);
  if (next != claimant_of_name_.end()) {
    prefix_of_name_[name] = next->second;
    sender_of_prefix_[next->second] = Sender{name, agent};
    claimant_of_name_.erase(next);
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
