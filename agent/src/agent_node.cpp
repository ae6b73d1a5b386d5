#include "flockmap/agent/agent_node.hpp"

#include <utility>

namespace flockmap::agent {

AgentNode::AgentNode(const AgentConfig& config, const core::Kinematics& start,
                     std::unique_ptr<Sensor> sensor)
    : config_(config),
      kin_(start),
      sensor_(std::move(sensor)),
      fusion_(config.cells, config.temporal) {}

protocol::Pose AgentNode::pose(core::Step t) const {
  protocol::Pose out;
  out.agent = config_.id;
  out.step = t;
  out.q = kin_.q;
  out.p = kin_.p;
  out.informed = informed_;
  return out;
}

void AgentNode::observe_poses(const std::vector<protocol::Pose>& members) {
  neighbour_ids_.clear();
  neighbour_kin_.clear();
  const double r2 = config_.comm_range * config_.comm_range;
  for (const auto& m : members) {
    if (m.agent == config_.id) continue;
    if ((m.q - kin_.q).squaredNorm() <= r2) {
      neighbour_ids_.push_back(m.agent);
      neighbour_kin_.push_back({m.q, m.p});
    }
  }
}

protocol::MeasurementReport AgentNode::sense(core::Step t) {
  protocol::MeasurementReport report{config_.id, t, sensor_->sense(kin_.q, t)};
  state_ = core::consensus_init(report.cells, config_.sensing_range, config_.consensus);
  return report;
}

protocol::Iterate AgentNode::iterate(core::Step t, int round) const {
  protocol::Iterate it;
  it.agent = config_.id;
  it.step = t;
  it.round = round;
  it.degree = static_cast<std::int32_t>(neighbour_ids_.size());
  it.neighbours = neighbour_ids_;
  it.sensing_range = config_.sensing_range;
  it.cells = state_;
  return it;
}

void AgentNode::consensus_round(const std::vector<const protocol::Iterate*>& neighbour_iterates,
                                int round) {
  std::vector<core::NodeView> views;
  views.reserve(neighbour_iterates.size());
  for (const auto* it : neighbour_iterates) {
    views.push_back({it->agent, it->degree, it->sensing_range, &it->cells});
  }
  const core::NodeView self{config_.id, static_cast<int>(neighbour_ids_.size()),
                            config_.sensing_range, &state_};
  state_ = core::consensus_update(self, views, config_.consensus, round);
}

void AgentNode::finish_consensus() {
  fusion_.add(core::consensus_result(state_, config_.consensus.design));
  state_.clear();
}

protocol::EstimateReport AgentNode::estimate_report(core::Step t) const {
  return {config_.id, t, fusion_.known_cells()};
}

void AgentNode::leave_role() { informed_ = false; }

void AgentNode::become_informed(const protocol::LeaderCommand& first) {
  informed_ = true;
  navigation_ = {kin_.q, first.q};
}

void AgentNode::control(const protocol::LeaderCommand* command) {
  core::Target target;
  const bool navigate = informed_ && command != nullptr;
  if (navigate) target = {command->q, command->p};
  const core::Vec2 u = core::flocking_control(kin_, neighbour_kin_, navigate ? &target : nullptr,
                                              navigate ? &navigation_ : nullptr, config_.flocking);
  if (core::integrate(kin_, u, config_.dt, config_.max_speed)) ++speed_clamps_;
}

}  // namespace flockmap::agent
