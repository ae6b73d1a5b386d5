#pragma once

#include <algorithm>

#include "flockmap/protocol/schedule.hpp"
#include "flockmap/scenario/scenario.hpp"

namespace flockmap::scenario {

/// The protocol schedule every process derives from the same scenario.
inline protocol::Schedule make_schedule(const Scenario& s) {
  protocol::Schedule out;
  out.agents = s.agents.count;
  out.capacity = std::max(s.agents.capacity, s.agents.count);
  out.steps = s.total_steps();
  out.sense_every = s.agents.sense_every;
  out.estimate_every = s.agents.estimate_every;
  out.rounds = s.consensus_iterations;
  out.informed = s.agents.informed;
  return out;
}

}  // namespace flockmap::scenario
