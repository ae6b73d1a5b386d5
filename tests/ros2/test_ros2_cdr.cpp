// The bytes of the ROS 2 messages of `flockmap-monitor --ros2` against their published field
// layouts: for each type, a sample whose serialized form (XCDR1, little endian, with the 4-byte
// encapsulation header 00 01 00 00) is written out here by hand, field by field, with the
// offsets and the padding that CDR's alignment rules give (each primitive aligned to its size
// from the start of the body, after the encapsulation header; a string is a uint32 length
// counting its NUL, the characters and the NUL; a sequence a uint32 count and its elements).
// The doubles and floats are given as their IEEE bit patterns.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>

#include "builtin_interfaces/msg/TimePubSubTypes.h"
#include "flockmap/ros2/messages.hpp"
#include "geometry_msgs/msg/PoseArrayPubSubTypes.h"
#include "grid_map_msgs/msg/GridMapPubSubTypes.h"
#include "nav_msgs/msg/OccupancyGridPubSubTypes.h"
#include "std_msgs/msg/HeaderPubSubTypes.h"

namespace {

using namespace flockmap;
using Bytes = std::vector<std::uint8_t>;

// The expected bytes, written field by field; at(n) checks the body offset reached.
class Golden {
 public:
  Golden() : b_{0x00, 0x01, 0x00, 0x00} {}  // encapsulation CDR_LE, options 0
  Golden& u8(std::uint8_t v) {
    b_.push_back(v);
    return *this;
  }
  Golden& u16(std::uint16_t v) {
    return u8(static_cast<std::uint8_t>(v & 0xff)).u8(static_cast<std::uint8_t>(v >> 8));
  }
  Golden& u32(std::uint32_t v) {
    return u16(static_cast<std::uint16_t>(v & 0xffff)).u16(static_cast<std::uint16_t>(v >> 16));
  }
  Golden& bits64(std::uint64_t v) {
    return u32(v & 0xffffffffu).u32(static_cast<std::uint32_t>(v >> 32));
  }
  Golden& str(const std::string& s) {
    u32(static_cast<std::uint32_t>(s.size() + 1));
    for (char c : s) u8(static_cast<std::uint8_t>(c));
    return u8(0);
  }
  Golden& pad(int n) {
    for (int i = 0; i < n; ++i) u8(0);
    return *this;
  }
  Golden& at(std::size_t offset) {
    REQUIRE(b_.size() - 4 == offset);
    return *this;
  }
  const Bytes& bytes() const { return b_; }

 private:
  Bytes b_;
};

constexpr std::uint64_t kZero = 0, kOne = 0x3FF0000000000000;

template <class Msg>
Bytes serialize(eprosima::fastdds::dds::TopicDataType& type, Msg& m) {
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&m)());
  REQUIRE(type.serialize(&m, &payload));
  return Bytes(payload.data, payload.data + payload.length);
}

template <class Msg>
Msg deserialize(eprosima::fastdds::dds::TopicDataType& type, const Bytes& b) {
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(b.size()));
  std::memcpy(payload.data, b.data(), b.size());
  payload.length = static_cast<std::uint32_t>(b.size());
  Msg m;
  REQUIRE(type.deserialize(&payload, &m));
  return m;
}

// Header of step 51 at dt 0.02: t = 1.02 s, so sec 1 and nanosec 20000000 (0x01312D00).
void golden_header(Golden& g) { g.at(0).u32(1).u32(20000000).str("map").at(16); }

// A 3 x 2 map: x_min 0.5, y_min -1, spacing 0.5; cells k = iy * 3 + ix.
wire::GlobalMap small_map() {
  wire::GlobalMap m;
  m.version(wire::PROTOCOL_VERSION);
  m.step(51);
  m.steps(100);
  m.x_min(0.5);
  m.y_min(-1.0);
  m.spacing(0.5);
  m.nx(3);
  m.ny(2);
  m.estimate({NAN, 2.0, 4.0, 2.5, NAN, 6.0});
  m.confidence({0.0, 0.25, 0.5, 1.0, 0.0, 2.0});
  return m;
}

}  // namespace

TEST_CASE("step_time: step * dt as seconds and nanoseconds, rounded") {
  auto t = ros2::step_time(51, 0.02);
  CHECK(t.sec() == 1);
  CHECK(t.nanosec() == 20000000u);
  t = ros2::step_time(0, 0.02);
  CHECK(t.sec() == 0);
  CHECK(t.nanosec() == 0u);
  t = ros2::step_time(299, 0.02);  // 5.98 s
  CHECK(t.sec() == 5);
  CHECK(t.nanosec() == 980000000u);
  t = ros2::step_time(3, 1.0 / 3.0);  // 1 s: not 0 s + 1000000000 ns
  CHECK(t.sec() == 1);
  CHECK(t.nanosec() == 0u);
}

TEST_CASE("occupancy_value: round(100 (v - min) / (max - min)), halves away from zero") {
  CHECK(ros2::occupancy_value(2.0, 2.0, 6.0) == 0);
  CHECK(ros2::occupancy_value(6.0, 2.0, 6.0) == 100);
  CHECK(ros2::occupancy_value(3.0, 2.0, 6.0) == 25);
  CHECK(ros2::occupancy_value(2.5, 2.0, 6.0) == 13);  // 12.5
  CHECK(ros2::occupancy_value(-1.0, -1.0, 0.0) == 0);
  CHECK(ros2::occupancy_value(4.0, 4.0, 4.0) == 0);  // one value only
}

TEST_CASE("wire type names are ROS 2's: pkg::msg::dds_::T_") {
  CHECK(std::string(builtin_interfaces::msg::dds_::Time_PubSubType().getName()) ==
        "builtin_interfaces::msg::dds_::Time_");
  CHECK(std::string(std_msgs::msg::dds_::Header_PubSubType().getName()) ==
        "std_msgs::msg::dds_::Header_");
  CHECK(std::string(nav_msgs::msg::dds_::OccupancyGrid_PubSubType().getName()) ==
        "nav_msgs::msg::dds_::OccupancyGrid_");
  CHECK(std::string(grid_map_msgs::msg::dds_::GridMap_PubSubType().getName()) ==
        "grid_map_msgs::msg::dds_::GridMap_");
  CHECK(std::string(geometry_msgs::msg::dds_::PoseArray_PubSubType().getName()) ==
        "geometry_msgs::msg::dds_::PoseArray_");
}

TEST_CASE("builtin_interfaces/Time: int32 sec, uint32 nanosec") {
  builtin_interfaces::msg::dds_::Time_PubSubType type;
  auto t = ros2::step_time(51, 0.02);
  const Bytes golden = {0x00, 0x01, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x00, 0x2D, 0x31, 0x01};
  CHECK(serialize(type, t) == golden);
  CHECK(deserialize<builtin_interfaces::msg::dds_::Time_>(type, golden) == t);
}

TEST_CASE("std_msgs/Header: Time stamp, string frame_id") {
  std_msgs::msg::dds_::Header_PubSubType type;
  std_msgs::msg::dds_::Header_ h;
  h.stamp(ros2::step_time(51, 0.02));
  h.frame_id("map");
  const Bytes golden = {0x00, 0x01, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x00, 0x2D,
                        0x31, 0x01, 0x04, 0x00, 0x00, 0x00, 'm',  'a',  'p',  0x00};
  CHECK(serialize(type, h) == golden);
  CHECK(deserialize<std_msgs::msg::dds_::Header_>(type, golden) == h);
}

TEST_CASE("geometry_msgs/PoseArray: Header header, Pose[] poses") {
  geometry_msgs::msg::dds_::PoseArray_PubSubType type;
  // One at rest, one heading along +x (yaw 0: the same orientation, w = 1).
  auto a = ros2::pose_array(51, {{1.5, -2.0, 0.0, 0.0}, {0.0, 1.0, 3.0, 0.0}}, 0.02);
  Golden g;
  golden_header(g);
  g.u32(2).pad(4).at(24);  // 2 poses; the first double aligned to 8
  g.bits64(0x3FF8000000000000).bits64(0xC000000000000000).bits64(kZero);  // 1.5, -2, 0
  g.bits64(kZero).bits64(kZero).bits64(kZero).bits64(kOne).at(80);        // 0, 0, 0, 1
  g.bits64(kZero).bits64(kOne).bits64(kZero);                             // 0, 1, 0
  g.bits64(kZero).bits64(kZero).bits64(kZero).bits64(kOne).at(136);
  CHECK(serialize(type, a) == g.bytes());
  CHECK(deserialize<geometry_msgs::msg::dds_::PoseArray_>(type, g.bytes()) == a);
}

TEST_CASE("pose_array: the orientation is the heading of the velocity") {
  auto a = ros2::pose_array(0, {{0, 0, 0.0, 2.0}, {0, 0, -1.0, 0.0}}, 0.02);
  REQUIRE(a.poses().size() == 2);
  const auto& up = a.poses()[0].orientation();  // yaw pi/2
  CHECK(up.x() == 0.0);
  CHECK(up.y() == 0.0);
  CHECK(up.z() == Approx(std::sqrt(0.5)).epsilon(1e-15));
  CHECK(up.w() == Approx(std::sqrt(0.5)).epsilon(1e-15));
  const auto& back = a.poses()[1].orientation();  // yaw pi
  CHECK(back.z() == 1.0);
  CHECK(std::abs(back.w()) < 1e-15);
}

TEST_CASE("nav_msgs/OccupancyGrid: Header header, MapMetaData info, int8[] data") {
  nav_msgs::msg::dds_::OccupancyGrid_PubSubType type;
  auto m = ros2::occupancy_grid(small_map(), 0.02);
  // Known estimates 2, 4, 2.5, 6: min 2, max 6; 2 -> 0, 4 -> 50, 2.5 -> 12.5 -> 13, 6 -> 100.
  Golden g;
  golden_header(g);
  g.u32(1).u32(20000000);         // 16: info.map_load_time = the stamp
  g.u32(0x3F000000);              // 24: resolution 0.5f
  g.u32(3).u32(2).pad(4).at(40);  // width 3, height 2; origin's doubles aligned to 8
  g.bits64(0x3FD0000000000000);   // 40: origin x = 0.5 - 0.25 = 0.25
  g.bits64(0xBFF4000000000000);   // 48: origin y = -1 - 0.25 = -1.25
  g.bits64(kZero).bits64(kZero).bits64(kZero).bits64(kZero).bits64(kOne).at(96);
  g.u32(6).u8(0xFF).u8(0).u8(50).u8(13).u8(0xFF).u8(100).at(106);  // -1 where unknown
  CHECK(serialize(type, m) == g.bytes());
  CHECK(deserialize<nav_msgs::msg::dds_::OccupancyGrid_>(type, g.bytes()) == m);
}

TEST_CASE("occupancy_grid: nothing known, every cell -1") {
  auto map = small_map();
  map.estimate(std::vector<double>(6, NAN));
  const auto m = ros2::occupancy_grid(map, 0.02);
  CHECK(m.data() == std::vector<std::int8_t>(6, -1));
}

TEST_CASE("grid_map_msgs/GridMap: header, info, layers, basic_layers, data, start indices") {
  grid_map_msgs::msg::dds_::GridMap_PubSubType type;
  auto m = ros2::grid_map(small_map(), 0.02);
  Golden g;
  golden_header(g);
  g.bits64(0x3FE0000000000000);  // 16: resolution 0.5
  g.bits64(0x3FF8000000000000);  // 24: length_x 3 * 0.5 = 1.5
  g.bits64(kOne);                // 32: length_y 2 * 0.5 = 1
  g.bits64(kOne);                // 40: centre x = 0.5 + 2 * 0.5 / 2 = 1
  g.bits64(0xBFE8000000000000);  // 48: centre y = -1 + 1 * 0.5 / 2 = -0.75
  g.bits64(kZero).bits64(kZero).bits64(kZero).bits64(kZero).bits64(kOne).at(96);
  g.u32(2).str("estimate").pad(3).at(116).str("confidence").pad(1).at(132);  // layers
  g.u32(1).str("estimate").pad(3).at(152);                                   // basic_layers
  g.u32(2);  // 152: two Float32MultiArray
  // grid_map's storage: column-major, element c * 3 + r for row r = 2 - ix, column c = 1 - iy.
  // estimate (ix, iy): (1,0) 2, (2,0) 4, (0,1) 2.5, (2,1) 6, (0,0) and (1,1) unknown, so
  // elements 0..5: (2,1) 6, (1,1) NaN, (0,1) 2.5, (2,0) 4, (1,0) 2, (0,0) NaN.
  const std::uint32_t nan = 0x7FC00000;
  const std::vector<std::uint32_t> estimate = {0x40C00000, nan,        0x40200000,
                                               0x40800000, 0x40000000, nan};
  // confidence alike: (2,1) 2, NaN, (0,1) 1, (2,0) 0.5, (1,0) 0.25, NaN.
  const std::vector<std::uint32_t> confidence = {0x40000000, nan,        0x3F800000,
                                                 0x3F000000, 0x3E800000, nan};
  for (const auto* layer : {&estimate, &confidence}) {
    g.u32(2);                                    // layout.dim: 2
    g.str("column_index").pad(3).u32(2).u32(6);  // 13 chars + pad; size ny, stride nx ny
    g.str("row_index").pad(2).u32(3).u32(3);     // 10 chars + pad; size nx, stride nx
    g.u32(0);                                    // data_offset
    g.u32(6);
    for (std::uint32_t f : *layer) g.u32(f);
  }
  g.at(332).u16(0).u16(0).at(336);  // outer_start_index, inner_start_index
  CHECK(serialize(type, m) == g.bytes());
  const auto back = deserialize<grid_map_msgs::msg::dds_::GridMap_>(type, g.bytes());
  CHECK(back.layers() == m.layers());
  CHECK(back.info() == m.info());
  CHECK(back.data()[0].layout() == m.data()[0].layout());
}
