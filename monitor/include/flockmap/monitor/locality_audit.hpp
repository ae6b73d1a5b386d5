#pragma once

#include <cstdint>
#include <map>
#include <vector>

#include "flockmap/monitor/monitor_runner.hpp"

namespace flockmap::monitor {

/// Checks, over a run, the invariant that local waiting rests on (docs/LOCALITY.md): every j
/// within r of i at step t is in i's wait set of t, the agents that can be within r of i then
/// given what i knew at the start of the step, their poses of t-1:
///   W_i(t) = { j : |q_i(t) - q_j(t-1)| <= r + d },  d = max_speed dt,
/// a member with no pose of t-1 (one that joined) being always in it. A j within r of i at t
/// but outside W_i(t) is a violation: it moved more than d in a step. Also counts the wait
/// sets' sizes, what an agent would wait for instead of every member. Built from the poses the
/// monitor takes, so it sees every step of every member.
class LocalityAudit final : public StepSink {
 public:
  /// `step_bound` is d; `range` is r.
  LocalityAudit(double range, double step_bound) : range_(range), bound_(step_bound) {}
  void on_step(const std::vector<protocol::Pose>& poses, const protocol::LeaderState& leader,
               const SeriesRow& row) override;

  std::uint64_t violations() const { return violations_; }
  /// Sum over agents and steps of |W_i(t)| (i itself left out), and of the other members.
  std::uint64_t waited() const { return waited_; }
  std::uint64_t others() const { return others_; }

 private:
  double range_, bound_;
  std::map<core::AgentId, core::Vec2> previous_;  ///< poses of the step before
  std::uint64_t violations_ = 0, waited_ = 0, others_ = 0;
};

}  // namespace flockmap::monitor
