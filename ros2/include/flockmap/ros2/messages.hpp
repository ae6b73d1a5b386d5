#pragma once

#include <cstdint>
#include <vector>

#include "builtin_interfaces/msg/Time.h"
#include "flockmap.h"
#include "geometry_msgs/msg/PoseArray.h"
#include "grid_map_msgs/msg/GridMap.h"
#include "nav_msgs/msg/OccupancyGrid.h"

/// The ROS 2 messages that `flockmap-monitor --ros2` publishes (ros2/README.md), made from
/// what the monitor publishes on flockmap/map and writes to trajectories.csv. Pure functions:
/// no DDS, no clock.
namespace flockmap::ros2 {

/// DDS topic names: ROS 2 topics /flockmap/map, /flockmap/grid_map, /flockmap/poses.
inline constexpr const char* kMapTopic = "rt/flockmap/map";
inline constexpr const char* kGridMapTopic = "rt/flockmap/grid_map";
inline constexpr const char* kPosesTopic = "rt/flockmap/poses";
/// Every header's frame: the scenario's plane, metres, x east and y north.
inline constexpr const char* kFrameId = "map";
/// The grid map's layers, in this order.
inline constexpr const char* kEstimateLayer = "estimate";
inline constexpr const char* kConfidenceLayer = "confidence";

/// The run's time at `step`: step * dt seconds from the run's start (the scenario's clock, as
/// a simulator's /clock would give it), as seconds and nanoseconds (0 .. 999999999, rounded to
/// the nearest).
builtin_interfaces::msg::dds_::Time_ step_time(std::int64_t step, double dt);

/// A known cell's occupancy value: round(100 (v - min) / (max - min)), halves away from zero,
/// 0 .. 100; 0 when max == min. @pre min <= v <= max.
std::int8_t occupancy_value(double v, double min, double max);

/// The map as an occupancy grid: row-major from the cell at (x_min, y_min), width nx, height
/// ny, resolution the spacing (float32), origin the lower-left corner of that cell, each known
/// cell's estimate scaled by occupancy_value with min and max the smallest and largest
/// estimate among the known cells of this map; -1 where unknown (all -1 if none is known).
/// Stamp and map_load_time: step_time(m.step(), dt).
nav_msgs::msg::dds_::OccupancyGrid_ occupancy_grid(const wire::GlobalMap& m, double dt);

/// The map as a grid_map_msgs/GridMap with float32 layers "estimate" and "confidence" (the
/// doubles rounded to the nearest float; NaN in both where a cell is unknown), basic layer
/// "estimate". grid_map's own storage: column-major (layout dim[0] "column_index", size ny,
/// stride nx ny; dim[1] "row_index", size nx, stride nx), row index r = nx - 1 - ix and column
/// index c = ny - 1 - iy (cell (0, 0) of grid_map is the one at the largest x and y), element
/// c nx + r. Resolution the spacing, length nx spacing by ny spacing, pose the centre of the
/// grid. Stamp: step_time(m.step(), dt).
grid_map_msgs::msg::dds_::GridMap_ grid_map(const wire::GlobalMap& m, double dt);

/// An agent's position and velocity (as trajectories.csv holds them).
struct AgentPose {
  double x = 0, y = 0, vx = 0, vy = 0;
};

/// The poses of a step, in the order given (the monitor: its members, ascending id): position
/// (x, y, 0); orientation the heading of the velocity, a rotation by atan2(vy, vx) about z
/// ((0, 0, sin(yaw / 2), cos(yaw / 2))), none (w = 1) when the velocity is 0. Stamp:
/// step_time(step, dt).
geometry_msgs::msg::dds_::PoseArray_ pose_array(std::int64_t step,
                                                const std::vector<AgentPose>& poses, double dt);

}  // namespace flockmap::ros2
