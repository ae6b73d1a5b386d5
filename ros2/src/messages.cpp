#include "flockmap/ros2/messages.hpp"

#include <cmath>
#include <string>

namespace flockmap::ros2 {

namespace {

std_msgs::msg::dds_::Header_ header(std::int64_t step, double dt) {
  std_msgs::msg::dds_::Header_ h;
  h.stamp(step_time(step, dt));
  h.frame_id(kFrameId);
  return h;
}

geometry_msgs::msg::dds_::Pose_ pose_at(double x, double y) {
  geometry_msgs::msg::dds_::Pose_ p;
  p.position().x(x);
  p.position().y(y);
  p.position().z(0.0);
  p.orientation().w(1.0);  // x, y, z 0
  return p;
}

std::size_t cells(const wire::GlobalMap& m) {
  return static_cast<std::size_t>(std::max(0, m.nx())) *
         static_cast<std::size_t>(std::max(0, m.ny()));
}

}  // namespace

builtin_interfaces::msg::dds_::Time_ step_time(std::int64_t step, double dt) {
  const double t = static_cast<double>(step) * dt;
  double sec = std::floor(t);
  long long ns = std::llround((t - sec) * 1e9);
  if (ns >= 1000000000LL) {
    sec += 1.0;
    ns -= 1000000000LL;
  }
  builtin_interfaces::msg::dds_::Time_ time;
  time.sec(static_cast<std::int32_t>(sec));
  time.nanosec(static_cast<std::uint32_t>(ns));
  return time;
}

std::int8_t occupancy_value(double v, double min, double max) {
  if (!(max > min)) return 0;
  return static_cast<std::int8_t>(std::lround(100.0 * (v - min) / (max - min)));
}

nav_msgs::msg::dds_::OccupancyGrid_ occupancy_grid(const wire::GlobalMap& m, double dt) {
  nav_msgs::msg::dds_::OccupancyGrid_ g;
  g.header(header(m.step(), dt));
  g.info().map_load_time(g.header().stamp());
  g.info().resolution(static_cast<float>(m.spacing()));
  g.info().width(static_cast<std::uint32_t>(m.nx()));
  g.info().height(static_cast<std::uint32_t>(m.ny()));
  g.info().origin(pose_at(m.x_min() - m.spacing() / 2, m.y_min() - m.spacing() / 2));
  const auto& e = m.estimate();
  const std::size_t n = std::min(cells(m), e.size());
  double lo = INFINITY, hi = -INFINITY;
  for (std::size_t k = 0; k < n; ++k) {
    if (std::isnan(e[k])) continue;
    lo = std::min(lo, e[k]);
    hi = std::max(hi, e[k]);
  }
  std::vector<std::int8_t> data(n, -1);
  for (std::size_t k = 0; k < n; ++k) {
    if (!std::isnan(e[k])) data[k] = occupancy_value(e[k], lo, hi);
  }
  g.data(std::move(data));
  return g;
}

grid_map_msgs::msg::dds_::GridMap_ grid_map(const wire::GlobalMap& m, double dt) {
  grid_map_msgs::msg::dds_::GridMap_ g;
  g.header(header(m.step(), dt));
  const double s = m.spacing();
  const auto nx = static_cast<std::uint32_t>(std::max(0, m.nx()));
  const auto ny = static_cast<std::uint32_t>(std::max(0, m.ny()));
  g.info().resolution(s);
  g.info().length_x(nx * s);
  g.info().length_y(ny * s);
  g.info().pose(pose_at(m.x_min() + (nx - 1.0) * s / 2, m.y_min() + (ny - 1.0) * s / 2));
  g.layers({kEstimateLayer, kConfidenceLayer});
  g.basic_layers({kEstimateLayer});
  std_msgs::msg::dds_::MultiArrayLayout_ layout;
  std_msgs::msg::dds_::MultiArrayDimension_ cols, rows;
  cols.label("column_index");
  cols.size(ny);
  cols.stride(nx * ny);
  rows.label("row_index");
  rows.size(nx);
  rows.stride(nx);
  layout.dim({cols, rows});
  layout.data_offset(0);
  const auto& e = m.estimate();
  const auto& c = m.confidence();
  const std::size_t n = cells(m);
  std::vector<float> est(n, NAN), conf(n, NAN);
  for (std::uint32_t iy = 0; iy < ny; ++iy) {
    for (std::uint32_t ix = 0; ix < nx; ++ix) {
      const std::size_t k = static_cast<std::size_t>(iy) * nx + ix;
      if (k >= e.size() || std::isnan(e[k])) continue;
      const std::size_t at = static_cast<std::size_t>(ny - 1 - iy) * nx + (nx - 1 - ix);
      est[at] = static_cast<float>(e[k]);
      conf[at] = k < c.size() ? static_cast<float>(c[k]) : NAN;
    }
  }
  std::vector<std_msgs::msg::dds_::Float32MultiArray_> data(2);
  data[0].layout(layout);
  data[0].data(std::move(est));
  data[1].layout(layout);
  data[1].data(std::move(conf));
  g.data(std::move(data));
  g.outer_start_index(0);
  g.inner_start_index(0);
  return g;
}

geometry_msgs::msg::dds_::PoseArray_ pose_array(std::int64_t step,
                                                const std::vector<AgentPose>& poses, double dt) {
  geometry_msgs::msg::dds_::PoseArray_ a;
  a.header(header(step, dt));
  std::vector<geometry_msgs::msg::dds_::Pose_> out;
  out.reserve(poses.size());
  for (const auto& p : poses) {
    auto q = pose_at(p.x, p.y);
    if (p.vx != 0.0 || p.vy != 0.0) {
      const double yaw = std::atan2(p.vy, p.vx);
      q.orientation().z(std::sin(yaw / 2));
      q.orientation().w(std::cos(yaw / 2));
    }
    out.push_back(q);
  }
  a.poses(std::move(out));
  return a;
}

}  // namespace flockmap::ros2
