#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "flockmap.h"
#include "flockmap/dds/participant.hpp"
#include "flockmap/ros2/messages.hpp"

namespace flockmap::ros2 {

/// Publishes a swarm's map and poses the way a ROS 2 Humble node on Fast DDS would
/// (ros2/README.md): a participant of its own, "flockmap-ros2", on the swarm's domain and
/// profile (to flockmap a tool: no user data, so no scenario), with three writers:
///   rt/flockmap/map       nav_msgs::msg::dds_::OccupancyGrid_  reliable, transient local, keep
///   last 1 rt/flockmap/grid_map  grid_map_msgs::msg::dds_::GridMap_   reliable, transient local,
///   keep last 1 rt/flockmap/poses     geometry_msgs::msg::dds_::PoseArray_ reliable, volatile,
///   keep last 10
/// (the poses: ROS 2's default QoS profile, what ros2 topic echo and rviz2 ask for).
class Publisher {
 public:
  /// Throws std::runtime_error if the participant or a writer cannot be created.
  Publisher(const dds::DdsOptions& options, double dt);
  /// Waits up to 2 s for the readers to acknowledge what was written, then deletes everything.
  ~Publisher();
  Publisher(const Publisher&) = delete;
  Publisher& operator=(const Publisher&) = delete;

  /// The map as an occupancy grid and as a grid map.
  void publish_map(const wire::GlobalMap& m);
  void publish_poses(std::int64_t step, const std::vector<AgentPose>& poses);

  std::uint64_t maps_sent() const { return maps_sent_; }
  std::uint64_t poses_sent() const { return poses_sent_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  double dt_;
  std::uint64_t maps_sent_ = 0;
  std::uint64_t poses_sent_ = 0;
};

}  // namespace flockmap::ros2
