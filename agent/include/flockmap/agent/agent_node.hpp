#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "flockmap/agent/sensor.hpp"
#include "flockmap/core/consensus.hpp"
#include "flockmap/core/flocking.hpp"
#include "flockmap/core/fusion.hpp"
#include "flockmap/protocol/messages.hpp"

namespace flockmap::agent {

struct AgentConfig {
  core::AgentId id = 0;
  int cells = 0;               ///< grid size
  double sensing_range = 1.0;  ///< r_s of this agent
  double comm_range = 1.0;     ///< r
  core::ConsensusParams consensus;
  core::TemporalMode temporal = core::TemporalMode::weighted;
  core::FlockingParams flocking;
  double dt = 0.01;
  double max_speed = std::numeric_limits<double>::infinity();  ///< scenario agents.max_speed
};

/// One sensor's per-step logic (Algorithm 1 and Algorithm 4), with explicit inputs and no
/// transport: the runner feeds it what the bus delivered, in id order.
class AgentNode {
 public:
  AgentNode(const AgentConfig& config, const core::Kinematics& start,
            std::unique_ptr<Sensor> sensor);

  core::AgentId id() const { return config_.id; }
  const AgentConfig& config() const { return config_; }
  const core::Kinematics& kinematics() const { return kin_; }
  bool informed() const { return informed_; }
  const std::vector<core::AgentId>& neighbours() const { return neighbour_ids_; }
  const core::TemporalFusion& fusion() const { return fusion_; }
  /// Steps at which the velocity was clamped to max_speed.
  std::uint64_t speed_clamps() const { return speed_clamps_; }

  protocol::Pose pose(core::Step t) const;

  /// The step's poses of every member (sorted by id, this agent's own included): fixes the
  /// neighbour set N_i(t) used by the consensus and the control of this step.
  void observe_poses(const std::vector<protocol::Pose>& members);

  /// Measures, starts the consensus of this step, and returns the readings for the monitor.
  protocol::MeasurementReport sense(core::Step t);
  /// The current consensus iterate, to send to the neighbours.
  protocol::Iterate iterate(core::Step t, int round) const;
  /// One consensus round with the neighbours' iterates of that round, in neighbours() order
  /// (a subset of them if some were not heard: the weights keep the degree this agent sent).
  void consensus_round(const std::vector<const protocol::Iterate*>& neighbour_iterates, int round);
  /// Ends the step's consensus and folds its result into the temporal fusion.
  void finish_consensus();

  protocol::EstimateReport estimate_report(core::Step t) const;

  /// The leader chose this agent: remember q_j(0) and q_t(0) for Algorithm 2.
  void become_informed(const protocol::LeaderCommand& first);
  /// No longer informed (the agent left the swarm and joins it again as an uninformed one).
  void leave_role();
  /// Computes u_i (with the leader's command if informed) and integrates one step.
  void control(const protocol::LeaderCommand* command);

 private:
  AgentConfig config_;
  core::Kinematics kin_;
  std::unique_ptr<Sensor> sensor_;
  bool informed_ = false;
  core::NavigationMemory navigation_;
  std::vector<core::AgentId> neighbour_ids_;
  std::vector<core::Kinematics> neighbour_kin_;
  core::ConsensusState state_;
  core::TemporalFusion fusion_;
  std::uint64_t speed_clamps_ = 0;
};

}  // namespace flockmap::agent
