// A ROS 2 node's view of /flockmap/map on Fast DDS, as rmw_fastrtps_cpp would set it up: a
// participant made from the default profile of an XML file alone (what
// FASTRTPS_DEFAULT_PROFILES_FILE gives a ROS 2 process; here ros2/fastdds-loopback.xml), the
// DDS topic rt/flockmap/map of type nav_msgs::msg::dds_::OccupancyGrid_, and the QoS rviz2's
// Map display asks for (reliable, transient local). None of flockmap's DDS code.
//
// usage: ros2_fastdds_reader PROFILE_XML DOMAIN UNTIL_SECONDS TIMEOUT_SECONDS
// Prints, for the first map stamped UNTIL_SECONDS or later, "occupancy_grid SEC NANOSEC FRAME"
// and "data V0 V1 ..." (the lines flockmap-cyclone-ros2-reader writes) and exits 0; 1 if none
// came within the timeout or DDS failed; 2 on bad arguments.
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <string>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include "nav_msgs/msg/OccupancyGridPubSubTypes.h"

using namespace eprosima::fastdds::dds;
using Grid = nav_msgs::msg::dds_::OccupancyGrid_;

namespace {

struct Listener : DataReaderListener {
  std::mutex m;
  std::condition_variable cv;
  double until = 0;
  long received = 0;
  bool got = false;
  Grid map;
  void on_data_available(DataReader* reader) override {
    Grid sample;
    SampleInfo info;
    while (reader->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      std::lock_guard<std::mutex> lock(m);
      ++received;
      const double t = sample.header().stamp().sec() + sample.header().stamp().nanosec() * 1e-9;
      if (!got && t >= until - 1e-6) {
        map = sample;
        got = true;
        cv.notify_all();
      }
    }
  }
};

}  // namespace

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: ros2_fastdds_reader PROFILE_XML DOMAIN UNTIL_SECONDS TIMEOUT\n");
    return 2;
  }
  auto* factory = DomainParticipantFactory::get_instance();
  if (factory->load_XML_profiles_file(argv[1]) != ReturnCode_t::RETCODE_OK) {
    std::fprintf(stderr, "ros2_fastdds_reader: %s: not a loadable Fast DDS profile file\n",
                 argv[1]);
    return 2;
  }
  Listener listener;
  listener.until = std::atof(argv[3]);
  const double timeout = std::atof(argv[4]);
  DomainParticipant* p =
      factory->create_participant(std::atoi(argv[2]), factory->get_default_participant_qos());
  if (p == nullptr) {
    std::fprintf(stderr, "ros2_fastdds_reader: cannot create the participant\n");
    return 1;
  }
  TypeSupport type(new nav_msgs::msg::dds_::OccupancyGrid_PubSubType());
  type.register_type(p);
  Topic* topic = p->create_topic("rt/flockmap/map", type.get_type_name(), TOPIC_QOS_DEFAULT);
  Subscriber* sub = p->create_subscriber(SUBSCRIBER_QOS_DEFAULT);
  DataReaderQos rq = DATAREADER_QOS_DEFAULT;
  rq.reliability().kind = RELIABLE_RELIABILITY_QOS;
  rq.durability().kind = TRANSIENT_LOCAL_DURABILITY_QOS;
  rq.history().kind = KEEP_LAST_HISTORY_QOS;
  rq.history().depth = 1;
  DataReader* reader = topic && sub ? sub->create_datareader(topic, rq, &listener) : nullptr;
  if (reader == nullptr) {
    std::fprintf(stderr, "ros2_fastdds_reader: cannot create the reader\n");
    return 1;
  }
  bool got = false;
  Grid map;
  long received = 0;
  {
    std::unique_lock<std::mutex> lock(listener.m);
    listener.cv.wait_for(lock, std::chrono::duration<double>(timeout),
                         [&] { return listener.got; });
    got = listener.got;
    map = listener.map;
    received = listener.received;
  }
  p->delete_contained_entities();
  factory->delete_participant(p);
  if (!got) {
    std::fprintf(stderr, "ros2_fastdds_reader: no map stamped %s s within %g s (%ld received)\n",
                 argv[3], timeout, received);
    return 1;
  }
  std::printf("occupancy_grid %d %u %s\ndata", map.header().stamp().sec(),
              map.header().stamp().nanosec(), map.header().frame_id().c_str());
  for (auto v : map.data()) std::printf(" %d", static_cast<int>(v));
  std::printf("\n");
  std::fprintf(stderr, "ros2_fastdds_reader: rt/flockmap/map: %ld maps, the last as above\n",
               received);
  return 0;
}
