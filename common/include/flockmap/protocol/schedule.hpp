#pragma once

#include "flockmap/core/types.hpp"

namespace flockmap::protocol {

/// When things happen in the lock-step protocol; every endpoint derives the same schedule
/// from the scenario, so no one has to be told.
struct Schedule {
  int agents = 0;        ///< agent ids 0 .. agents-1 start the run
  int capacity = 0;      ///< ids 0 .. capacity-1 may take part (joining agents: agents ..)
  /// A membership change proposed at step t takes effect at t + view_delay (Membership).
  int view_delay = 3;
  core::Step steps = 1;  ///< steps 0 .. steps-1
  int sense_every = 1;   ///< a sensing step (measure, consensus, fuse) when step % sense_every == 0
  int estimate_every = 1;  ///< agents publish their fused map when step % estimate_every == 0
  int rounds = 1;          ///< consensus iterations L per sensing step
  int informed = 0;        ///< how many agents the leader informs
  /// With neighbour-only poses (LocalityPlan), an agent's pose of every beacon_every-th step
  /// goes to everyone: where every member is, at most that many steps old. A join takes
  /// effect just after a beacon step, so that the joiner reads the members' poses of it.
  int beacon_every = 10;

  bool senses(core::Step t) const { return t % sense_every == 0; }
  bool publishes_estimate(core::Step t) const { return t % estimate_every == 0 || t == steps - 1; }
  bool beacon(core::Step t) const { return t % beacon_every == 0; }
  /// The first step from `t` on at which an agent may join (the one after a beacon step).
  core::Step join_step_from(core::Step t) const {
    const core::Step after = std::max<core::Step>(t - 1, 0);
    return (after + beacon_every - 1) / beacon_every * beacon_every + 1;
  }
  /// Steps at which the leader chooses informed agents (tracking starts at step 0).
  bool selects(core::Step t) const { return t == 0 && informed > 0; }
};

}  // namespace flockmap::protocol
