#include "flockmap/ros2/publisher.hpp"

#include <stdexcept>
#include <string>

#include <spdlog/spdlog.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "geometry_msgs/msg/PoseArrayPubSubTypes.h"
#include "grid_map_msgs/msg/GridMapPubSubTypes.h"
#include "nav_msgs/msg/OccupancyGridPubSubTypes.h"

namespace flockmap::ros2 {

namespace fdds = eprosima::fastdds::dds;

struct Publisher::Impl {
  fdds::DomainParticipant* participant = nullptr;
  fdds::Publisher* publisher = nullptr;
  fdds::DataWriter* map = nullptr;
  fdds::DataWriter* grid_map = nullptr;
  fdds::DataWriter* poses = nullptr;

  fdds::DataWriter* writer(const char* topic, fdds::TopicDataType* type, bool latched) {
    fdds::TypeSupport ts(type);
    if (ts.register_type(participant) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error(std::string("--ros2: cannot register the type ") +
                               ts.get_type_name());
    }
    fdds::Topic* t = participant->create_topic(topic, ts.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    if (t == nullptr)
      throw std::runtime_error(std::string("--ros2: cannot create the topic ") + topic);
    fdds::DataWriterQos q = publisher->get_default_datawriter_qos();
    q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    q.durability().kind =
        latched ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
    q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    q.history().depth = latched ? 1 : 10;
    fdds::DataWriter* w = publisher->create_datawriter(t, q);
    if (w == nullptr)
      throw std::runtime_error(std::string("--ros2: cannot create the writer of ") + topic);
    return w;
  }
};

Publisher::Publisher(const dds::DdsOptions& options, double dt) : impl_(new Impl), dt_(dt) {
  dds::DdsOptions o = options;
  o.scenario_hash = 0;  // a tool to the swarm
  impl_->participant = dds::create_participant(o, "flockmap-ros2", nullptr);
  try {
    impl_->publisher = impl_->participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    if (impl_->publisher == nullptr)
      throw std::runtime_error("--ros2: cannot create the publisher");
    impl_->map =
        impl_->writer(kMapTopic, new nav_msgs::msg::dds_::OccupancyGrid_PubSubType(), true);
    impl_->grid_map =
        impl_->writer(kGridMapTopic, new grid_map_msgs::msg::dds_::GridMap_PubSubType(), true);
    impl_->poses =
        impl_->writer(kPosesTopic, new geometry_msgs::msg::dds_::PoseArray_PubSubType(), false);
  } catch (...) {
    dds::destroy_participant(impl_->participant);
    throw;
  }
  spdlog::info(
      "--ros2: publishing /flockmap/map (nav_msgs/OccupancyGrid), /flockmap/grid_map "
      "(grid_map_msgs/GridMap) and /flockmap/poses (geometry_msgs/PoseArray) on DDS "
      "domain {} (ROS_DOMAIN_ID={}), frame {}",
      o.domain, o.domain, kFrameId);
}

Publisher::~Publisher() {
  for (auto* w : {impl_->map, impl_->grid_map, impl_->poses}) {
    if (w != nullptr) w->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
  }
  dds::destroy_participant(impl_->participant);
}

void Publisher::publish_map(const wire::GlobalMap& m) {
  auto grid = occupancy_grid(m, dt_);
  auto layers = grid_map(m, dt_);
  if (!impl_->map->write(&grid) || !impl_->grid_map->write(&layers)) {
    spdlog::warn("--ros2: writing the map of step {} failed", m.step());
    return;
  }
  ++maps_sent_;
}

void Publisher::publish_poses(std::int64_t step, const std::vector<AgentPose>& poses) {
  auto a = pose_array(step, poses, dt_);
  if (!impl_->poses->write(&a)) {
    spdlog::warn("--ros2: writing the poses of step {} failed", step);
    return;
  }
  ++poses_sent_;
}

}  // namespace flockmap::ros2
