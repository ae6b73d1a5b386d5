#pragma once

#include <vector>

#include "flockmap/core/path.hpp"
#include "flockmap/protocol/bus.hpp"
#include "flockmap/protocol/schedule.hpp"

namespace flockmap::leader {

/// The virtual leader (ALGORITHMS.md section 9): moves the target along the sweep, chooses
/// the informed agents (the k closest to the target at a selection step, or when an informed
/// agent is lost) and sends the target to those agents only. Non-blocking, like AgentRunner.
class LeaderRunner {
 public:
  /// @pre bus outlives the runner.
  LeaderRunner(protocol::Bus& bus, core::SweepPath path, const protocol::Schedule& schedule,
               double dt);

  bool poll();
  bool finished() const { return step_ >= schedule_.steps; }
  core::Step step() const { return step_; }
  const std::vector<core::AgentId>& informed() const { return informed_; }
  const core::SweepPath& path() const { return path_; }
  /// Agents whose pose the last poll() was waiting for.
  const std::vector<core::AgentId>& waiting_for() const { return waiting_for_; }
  /// Informed agents chosen after a loss, over the whole run.
  int replacements() const { return replacements_; }

 private:
  bool advance();

  protocol::Bus& bus_;
  core::SweepPath path_;
  protocol::Schedule schedule_;
  double dt_;
  core::Step step_ = 0;
  std::vector<core::AgentId> informed_;
  int replacements_ = 0;
  std::vector<core::AgentId> waiting_for_;
};

}  // namespace flockmap::leader
