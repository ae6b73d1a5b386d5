#include "flockmap/protocol/mailbox.hpp"

#include <limits>

namespace flockmap::protocol {

namespace {
// Erases the entries of a map keyed by (step, ...) or by step whose step is below `step`.
template <class Map, class Key>
void erase_below(Map& map, const Key& first_kept) {
  map.erase(map.begin(), map.lower_bound(first_kept));
}
}  // namespace

void Mailbox::release_before(Step step) {
  constexpr AgentId kFirst = std::numeric_limits<AgentId>::min();
  erase_below(poses_, std::make_pair(step, kFirst));
  erase_below(iterates_, std::make_tuple(step, std::numeric_limits<std::int32_t>::min(), kFirst));
  erase_below(commands_, step);
  erase_below(roles_, std::make_pair(step, kFirst));
  erase_below(leader_states_, step);
  erase_below(measurements_, std::make_pair(step, kFirst));
  erase_below(estimates_, std::make_pair(step, kFirst));
}

}  // namespace flockmap::protocol
