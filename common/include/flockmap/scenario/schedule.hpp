#pragma once

#include <algorithm>

#include "flockmap/protocol/locality.hpp"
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

/// Who receives whose poses (protocol/locality.hpp), from the same scenario.
inline protocol::LocalityPlan make_locality(const Scenario& s) {
  return protocol::LocalityPlan::for_swarm(s.agents.comm_range, s.agents.max_speed * s.dt,
                                           make_schedule(s).beacon_every);
}

}  // namespace flockmap::scenario
