// cyclone_echo: the second independent subscriber, on Cyclone DDS in a process of its own, with
// decoders that Cyclone's idlc generated from ros2_types.idl (Cyclone's own CDR code, not netpen's).
// The Cyclone configuration comes from CYCLONEDDS_URI (the test points it at the loopback file).
// Prints the first sample of each topic (echo_format.hpp) and exits 0; 1 when one is missing.
//   cyclone_echo DOMAIN TIMEOUT_S TOPIC...   TOPIC: odometry | pose | tf | tf_static | image
#include <dds/dds.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "echo_format.hpp"
#include "ros2_types.h"

namespace {

echo::Pose pose_of(const geometry_msgs_msg_dds__Pose_& p) {
  return {{p.position.x, p.position.y, p.position.z}, {p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w}};
}

struct Reader {
  std::string what;
  dds_entity_t reader = 0;
  bool done = false;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: cyclone_echo DOMAIN TIMEOUT_S TOPIC...\n");
    return 2;
  }
  const auto domain = static_cast<dds_domainid_t>(std::atoi(argv[1]));
  const double timeout_s = std::atof(argv[2]);
  const dds_entity_t pp = dds_create_participant(domain, nullptr, nullptr);
  if (pp < 0) {
    std::fprintf(stderr, "cyclone_echo: cannot create a participant: %s\n", dds_strretcode(pp));
    return 2;
  }
  std::vector<Reader> readers;
  for (int i = 3; i < argc; ++i) {
    const std::string what = argv[i];
    const dds_topic_descriptor_t* desc = nullptr;
    std::string topic;
    bool latched = false;
    if (what == "odometry") topic = "rt/netpen/estimate", desc = &nav_msgs_msg_dds__Odometry__desc;
    else if (what == "pose") topic = "rt/netpen/localizer/pose", desc = &geometry_msgs_msg_dds__PoseWithCovarianceStamped__desc;
    else if (what == "tf") topic = "rt/tf", desc = &tf2_msgs_msg_dds__TFMessage__desc;
    else if (what == "tf_static") topic = "rt/tf_static", desc = &tf2_msgs_msg_dds__TFMessage__desc, latched = true;
    else if (what == "image") topic = "rt/camera/image_raw", desc = &sensor_msgs_msg_dds__Image__desc;
    else {
      std::fprintf(stderr, "cyclone_echo: unknown topic '%s'\n", what.c_str());
      return 2;
    }
    dds_qos_t* qos = dds_create_qos();
    dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
    dds_qset_durability(qos, latched ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
    dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, latched ? 1 : 10);
    const dds_entity_t t = dds_create_topic(pp, desc, topic.c_str(), qos, nullptr);
    const dds_entity_t r = t < 0 ? t : dds_create_reader(pp, t, qos, nullptr);
    dds_delete_qos(qos);
    if (r < 0) {
      std::fprintf(stderr, "cyclone_echo: cannot subscribe to %s: %s\n", topic.c_str(), dds_strretcode(r));
      return 2;
    }
    readers.push_back({what, r});
  }

  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  std::size_t left = readers.size();
  while (left > 0 && std::chrono::steady_clock::now() < end) {
    for (Reader& r : readers) {
      if (r.done) continue;
      void* samples[1] = {nullptr};
      dds_sample_info_t info;
      const dds_return_t n = dds_take(r.reader, samples, &info, 1, 1);
      if (n <= 0) continue;
      if (info.valid_data) {
        r.done = true;
        --left;
        if (r.what == "odometry") {
          const auto* m = static_cast<const nav_msgs_msg_dds__Odometry_*>(samples[0]);
          echo::print_odometry(m->header.frame_id, m->child_frame_id, m->header.stamp.sec, m->header.stamp.nanosec,
                               pose_of(m->pose.pose), m->pose.covariance);
        } else if (r.what == "pose") {
          const auto* m = static_cast<const geometry_msgs_msg_dds__PoseWithCovarianceStamped_*>(samples[0]);
          echo::print_pose(m->header.frame_id, pose_of(m->pose.pose), m->pose.covariance);
        } else if (r.what == "tf" || r.what == "tf_static") {
          const auto* m = static_cast<const tf2_msgs_msg_dds__TFMessage_*>(samples[0]);
          std::vector<echo::Transform> ts;
          for (uint32_t k = 0; k < m->transforms._length; ++k) {
            const auto& t = m->transforms._buffer[k];
            ts.push_back({t.header.frame_id, t.child_frame_id,
                          {t.transform.translation.x, t.transform.translation.y, t.transform.translation.z},
                          {t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z, t.transform.rotation.w}});
          }
          echo::print_tf(r.what, ts);
        } else if (r.what == "image") {
          const auto* m = static_cast<const sensor_msgs_msg_dds__Image_*>(samples[0]);
          echo::print_image(m->header.frame_id, m->width, m->height, m->encoding, m->step, m->data._buffer, m->data._length);
        }
      }
      dds_return_loan(r.reader, samples, n);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  for (const Reader& r : readers) {
    if (!r.done) std::printf("missing %s\n", r.what.c_str());
  }
  std::fflush(stdout);
  dds_delete(pp);
  return left == 0 ? 0 : 1;
}
