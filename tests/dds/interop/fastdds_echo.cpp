// fastdds_echo: an independent ROS 2 subscriber built on eProsima Fast DDS (the default ROS 2
// middleware's stack) with decoders that fastddsgen generated from ros2_types.idl. It subscribes, on
// loopback only, to the topics netpen publishes and prints the first sample of each as one line
// (echo_format.hpp), then exits 0; exit 1 when a topic is still missing at the timeout.
//   fastdds_echo DOMAIN TIMEOUT_S TOPIC...   TOPIC: odometry | pose | tf | tf_static | image
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "echo_format.hpp"
#include "ros2_typesPubSubTypes.h"

using namespace eprosima::fastdds::dds;
namespace gm = geometry_msgs::msg::dds_;

namespace {

echo::Pose pose_of(const gm::Pose_& p) {
  return {{p.position().x(), p.position().y(), p.position().z()},
          {p.orientation().x(), p.orientation().y(), p.orientation().z(), p.orientation().w()}};
}

std::vector<echo::Transform> transforms_of(const tf2_msgs::msg::dds_::TFMessage_& m) {
  std::vector<echo::Transform> out;
  for (const auto& t : m.transforms()) {
    out.push_back({t.header().frame_id(), t.child_frame_id(),
                   {t.transform().translation().x(), t.transform().translation().y(), t.transform().translation().z()},
                   {t.transform().rotation().x(), t.transform().rotation().y(), t.transform().rotation().z(),
                    t.transform().rotation().w()}});
  }
  return out;
}

struct Reader {
  std::string what;
  DataReader* reader = nullptr;
  bool done = false;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: fastdds_echo DOMAIN TIMEOUT_S TOPIC...\n");
    return 2;
  }
  const int domain = std::atoi(argv[1]);
  const double timeout_s = std::atof(argv[2]);

  // Loopback only: the UDPv4 transport on 127.0.0.1 (no shared memory), discovery also by unicast to
  // 127.0.0.1 (netpen's Cyclone configuration sends no multicast).
  DomainParticipantQos pqos;
  pqos.name("fastdds_echo");
  pqos.transport().use_builtin_transports = false;
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList.push_back("127.0.0.1");
  pqos.transport().user_transports.push_back(udp);
  eprosima::fastrtps::rtps::Locator_t peer;
  peer.kind = LOCATOR_KIND_UDPv4;
  eprosima::fastrtps::rtps::IPLocator::setIPv4(peer, 127, 0, 0, 1);
  pqos.wire_protocol().builtin.initialPeersList.push_back(peer);
  DomainParticipant* pp = DomainParticipantFactory::get_instance()->create_participant(domain, pqos);
  if (pp == nullptr) {
    std::fprintf(stderr, "fastdds_echo: cannot create a participant\n");
    return 2;
  }
  Subscriber* sub = pp->create_subscriber(SUBSCRIBER_QOS_DEFAULT);

  TypeSupport odom_t(new nav_msgs::msg::dds_::Odometry_PubSubType());
  TypeSupport pose_t(new gm::PoseWithCovarianceStamped_PubSubType());
  TypeSupport tf_t(new tf2_msgs::msg::dds_::TFMessage_PubSubType());
  TypeSupport image_t(new sensor_msgs::msg::dds_::Image_PubSubType());
  for (TypeSupport* t : {&odom_t, &pose_t, &tf_t, &image_t}) t->register_type(pp);

  std::vector<Reader> readers;
  for (int i = 3; i < argc; ++i) {
    const std::string what = argv[i];
    std::string topic, type;
    bool latched = false;
    if (what == "odometry") topic = "rt/netpen/estimate", type = odom_t.get_type_name();
    else if (what == "pose") topic = "rt/netpen/localizer/pose", type = pose_t.get_type_name();
    else if (what == "tf") topic = "rt/tf", type = tf_t.get_type_name();
    else if (what == "tf_static") topic = "rt/tf_static", type = tf_t.get_type_name(), latched = true;
    else if (what == "image") topic = "rt/camera/image_raw", type = image_t.get_type_name();
    else {
      std::fprintf(stderr, "fastdds_echo: unknown topic '%s'\n", what.c_str());
      return 2;
    }
    Topic* t = pp->create_topic(topic, type, TOPIC_QOS_DEFAULT);
    DataReaderQos rq = DATAREADER_QOS_DEFAULT;
    rq.reliability().kind = RELIABLE_RELIABILITY_QOS;
    rq.durability().kind = latched ? TRANSIENT_LOCAL_DURABILITY_QOS : VOLATILE_DURABILITY_QOS;
    rq.history().kind = KEEP_LAST_HISTORY_QOS;
    rq.history().depth = latched ? 1 : 10;
    rq.data_sharing().off();
    readers.push_back({what, sub->create_datareader(t, rq)});
  }

  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  std::size_t left = readers.size();
  while (left > 0 && std::chrono::steady_clock::now() < end) {
    for (Reader& r : readers) {
      if (r.done) continue;
      SampleInfo info;
      bool got = false;
      if (r.what == "odometry") {
        nav_msgs::msg::dds_::Odometry_ m;
        if (r.reader->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK && info.valid_data) {
          got = true;
          std::array<double, 36> cov = m.pose().covariance();
          echo::print_odometry(m.header().frame_id(), m.child_frame_id(), m.header().stamp().sec(),
                               m.header().stamp().nanosec(), pose_of(m.pose().pose()), cov.data());
        }
      } else if (r.what == "pose") {
        gm::PoseWithCovarianceStamped_ m;
        if (r.reader->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK && info.valid_data) {
          got = true;
          std::array<double, 36> cov = m.pose().covariance();
          echo::print_pose(m.header().frame_id(), pose_of(m.pose().pose()), cov.data());
        }
      } else if (r.what == "tf" || r.what == "tf_static") {
        tf2_msgs::msg::dds_::TFMessage_ m;
        if (r.reader->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK && info.valid_data) {
          got = true;
          echo::print_tf(r.what, transforms_of(m));
        }
      } else if (r.what == "image") {
        sensor_msgs::msg::dds_::Image_ m;
        if (r.reader->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK && info.valid_data) {
          got = true;
          echo::print_image(m.header().frame_id(), m.width(), m.height(), m.encoding(), m.step(), m.data().data(),
                            m.data().size());
        }
      }
      if (got) {
        r.done = true;
        --left;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  for (const Reader& r : readers) {
    if (!r.done) std::printf("missing %s\n", r.what.c_str());
  }
  std::fflush(stdout);
  pp->delete_contained_entities();
  DomainParticipantFactory::get_instance()->delete_participant(pp);
  return left == 0 ? 0 : 1;
}
