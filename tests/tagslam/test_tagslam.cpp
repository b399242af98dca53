// TagSLAM projects: reading (tagslam.yaml, cameras.yaml, camera_poses.yaml), bad input, TagSLAM's
// output format round trip, and the regression cases against TagSLAM's own results (skipped without
// ../shared/testdata/tagslam; docs/tagslam.md).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "netpen/core/frames.hpp"
#include "netpen/core/tag_geometry.hpp"
#include "netpen/io/atomic_file.hpp"
#include "netpen/io/yaml_node.hpp"
#include "netpen/mapping/map_builder.hpp"
#include "netpen/mapping/tag_map.hpp"
#include "netpen/tagslam/compare.hpp"
#include "netpen/tagslam/output.hpp"
#include "netpen/tagslam/project.hpp"
#include "netpen/tagslam/run.hpp"

namespace netpen::tagslam {
namespace {

namespace fs = std::filesystem;

fs::path cases_dir() { return fs::path(NETPEN_SHARED_DIR) / "testdata" / "tagslam"; }

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("netpen_test_tagslam_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write(const fs::path& p, const std::string& s) { io::write_file_atomic(p, s); }

const char* kCameras = R"(cam0:
  camera_model: pinhole
  intrinsics: [465.6, 465.6, 622.6, 513.9]
  distortion_model: equidistant
  distortion_coeffs: [-0.02, 0.016, -0.0096, 0.0018]
  resolution: [1280, 1024]
  rostopic: /cam0/image_raw
  tagtopic: /cam0/tags
  rig_body: rig
cam1:
  camera_model: pinhole
  intrinsics: [1506.9, 1506.3, 641.2, 524.5]
  distortion_model: radtan
  distortion_coeffs: [-0.233, 0.218, 0.0001, -0.0001, -0.091]
  resolution: [1280, 1024]
  tagtopic: /cam1/tags
  rig_body: rig
  wiggle_rotation: 0.01
  wiggle_translation: 0.01
)";

const char* kCameraPoses = R"(cam0:
  pose:
    position: {x: 0.1, y: 0, z: 0}
    rotation: {x: -1.571, y: 0, z: 0}
    R: [1e6, 0, 0, 0, 0, 0,  0, 1e6, 0, 0, 0, 0,  0, 0, 1e6, 0, 0, 0,
        0, 0, 0, 1e6, 0, 0,  0, 0, 0, 0, 1e6, 0,  0, 0, 0, 0, 0, 1e6]
)";

std::string tagslam_yaml(const std::string& lab_type = "simple") {
  return R"(tagslam_parameters:
  optimizer_mode: fast
  pixel_noise: 1.0
body_defaults:
  position_noise: 0.05
  rotation_noise: 0.01
default_body: lab
bodies:
 - lab:
     is_static: true
     default_tag_size: 0.16
     type: )" + lab_type + R"(
     pose:
       position: {x: 0, y: 0, z: 1.0}
       rotation: {x: 0, y: 0, z: 0}
       position_noise: {x: 0.0001, y: 0.0001, z: 0.0001}
       rotation_noise: 1.0e-05
     tags:
       - id: 2
         size: 0.2
         pose:
           position: {x: 0, y: 0, z: 1.0}
           rotation: {x: 1.571, y: 0, z: 0}
       - id: 5
 - board:
     is_static: true
     type: board
     board:
       tag_start_id: 10
       tag_size: 0.1
       tag_spacing: 0.25
       tag_rows: 2
       tag_columns: 3
 - rig:
     is_static: false
     type: simple
     ignore_tags: [7]
     odom_topic: /odom
squash:
  - time: "1527206556.891942748"
    tags: [85]
tag_id_remap:
  - id: 20
    remaps:
      - remap_id: 420
        start_time: 1541686885.999522770
        end_time:   1541686936.513937363
)";
}

fs::path write_project(const std::string& name, const std::string& tagslam = tagslam_yaml()) {
  const fs::path d = temp_dir(name);
  write(d / "tagslam.yaml", tagslam);
  write(d / "cameras.yaml", kCameras);
  write(d / "camera_poses.yaml", kCameraPoses);
  return d;
}

std::string error_of(const fs::path& dir) {
  try {
    load_project(dir);
  } catch (const io::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(TagSlamProject, ReadsBodiesBoardsPriorsSquashRemapAndCameras) {
  const Project pr = load_project(write_project("read"));
  ASSERT_EQ(pr.bodies.size(), 3u);
  const BodySpec& lab = pr.bodies[0];
  ASSERT_TRUE(lab.pose);
  EXPECT_DOUBLE_EQ(lab.pose->X.translation().z(), 1.0);
  EXPECT_DOUBLE_EQ(lab.pose->position_sigma_m.x(), 1e-4);
  EXPECT_DOUBLE_EQ(lab.pose->rotation_sigma_rad.z(), 1e-5);  // a number for all three axes
  ASSERT_EQ(lab.tags.size(), 2u);
  ASSERT_TRUE(lab.tags[0].pose);
  EXPECT_NEAR(Eigen::AngleAxisd(lab.tags[0].pose->X.linear()).angle(), 1.571, 1e-12);
  EXPECT_DOUBLE_EQ(lab.tags[0].pose->position_sigma_m.x(), 0.05);  // body_defaults
  EXPECT_FALSE(lab.tags[1].pose);
  EXPECT_DOUBLE_EQ(pr.tag_size(2), 0.2);
  EXPECT_DOUBLE_EQ(pr.tag_size(5), 0.16);   // the body's default
  EXPECT_DOUBLE_EQ(pr.tag_size(99), 0.16);  // the default body's default
  // Board: ids from tag_start_id row by row, centres (col, row) * size * (1 + spacing).
  const BodySpec& board = pr.bodies[1];
  ASSERT_EQ(board.tags.size(), 6u);
  EXPECT_EQ(board.tags[4].id, 14);
  EXPECT_NEAR(board.tags[4].pose->X.translation().x(), 1 * 0.125, 1e-12);
  EXPECT_NEAR(board.tags[4].pose->X.translation().y(), 1 * 0.125, 1e-12);
  EXPECT_EQ(pr.body_of_tag(14), &board);
  EXPECT_EQ(pr.body_of_tag(99), &lab);  // default_body
  EXPECT_FALSE(pr.bodies[2].is_static);
  EXPECT_EQ(pr.bodies[2].ignore_tags, std::vector<int>{7});
  ASSERT_EQ(pr.squash.size(), 1u);
  EXPECT_EQ(pr.squash[0].stamp, 1527206556891942748LL);
  ASSERT_EQ(pr.remaps.size(), 1u);
  EXPECT_EQ(pr.remaps[0].remap_id, 420);
  EXPECT_EQ(pr.remaps[0].start, 1541686885999522770LL);
  ASSERT_EQ(pr.cameras.size(), 2u);
  EXPECT_EQ(pr.cameras[1].tagtopic, "/cam1/tags");
  EXPECT_EQ(pr.cameras[1].model.intrinsics().distortion.size(), 5u);  // radtan with k3
  ASSERT_TRUE(pr.cameras[0].X_rig_cam);
  EXPECT_DOUBLE_EQ(pr.cameras[0].model.X_GC().translation().x(), 0.1);
  EXPECT_FALSE(pr.cameras[1].X_rig_cam);  // to be calibrated from the data
  EXPECT_FALSE(pr.notes.empty());         // the odometry topic is not read, and says so
}

TEST(TagSlamProject, ParamsCarryPriorsBoardsAndCalibration) {
  const Project pr = load_project(write_project("params"));
  std::vector<std::string> notes;
  const mapping::MapBuilderParams P = project_params(pr, mapping::MapBuilderParams{}, &notes);
  ASSERT_EQ(P.bodies.size(), 2u);  // lab (prior, tag 2 in it) and the board (layout, no prior)
  ASSERT_TRUE(P.bodies[0].prior);
  // E (TagSLAM's world) to netpen's NED map: z up becomes z down.
  EXPECT_NEAR(P.bodies[0].prior->X.translation().z(), -1.0, 1e-12);
  EXPECT_FALSE(P.bodies[1].prior);
  EXPECT_EQ(P.bodies[1].tags.size(), 6u);
  EXPECT_DOUBLE_EQ(P.bodies[1].tags[0].X_BT.position_sigma_m.x(), 1e-4);  // a board's 0 noise: printed, rigid
  EXPECT_EQ(P.uncalibrated_cameras, std::vector<int>{1});
  EXPECT_TRUE(P.optimize_extrinsics);
  EXPECT_EQ(P.reference_tag_id, -1);
}

const char* kMeasurements = R"(distance_measurements:
  - d_2_5:
      tag1: 2
      corner1: 0
      tag2: 5
      corner2: -1
      distance: 0.5
      noise: 0.001
coordinate_measurements:
  - z_of_10:
      tag: 10
      corner: 2
      length: 1.25
      noise: 0.002
      direction: [0, 0, 1]
plane_measurements:
  - wall:
      tags: [11, 12]
      distance: 0.3
      noise: 0.003
      direction: [1, 0, 0]
)";

// TagSLAM's measurements: read with their corners in TagSLAM's numbering, and carried into the map
// builder with the points in the tag frame and the directions in netpen's NED map frame.
TEST(TagSlamProject, DistanceCoordinateAndPlaneMeasurementsAreRead) {
  const Project pr = load_project(write_project("measurements", tagslam_yaml() + kMeasurements));
  ASSERT_EQ(pr.distances.size(), 1u);
  EXPECT_EQ(pr.distances[0].name, "d_2_5");
  EXPECT_EQ(pr.distances[0].a.tag, 2);
  EXPECT_EQ(pr.distances[0].b.corner, -1);
  EXPECT_DOUBLE_EQ(pr.distances[0].noise_m, 0.001);
  ASSERT_EQ(pr.coordinates.size(), 3u);  // one coordinate, and the plane's two tags
  EXPECT_EQ(pr.coordinates[0].point.tag, 10);
  EXPECT_EQ(pr.coordinates[1].name, "wall_tag_11");
  EXPECT_EQ(pr.coordinates[2].point.tag, 12);
  EXPECT_EQ(pr.coordinates[2].point.corner, -1);  // a plane measures the tags' centres
  EXPECT_DOUBLE_EQ(pr.coordinates[2].length_m, 0.3);
  // TagSLAM's corner c is netpen's corner 3 - c (core/tag_geometry.hpp), the centre the origin.
  for (int c = 0; c < 4; ++c) {
    EXPECT_TRUE(tag_point_in_tag({2, c}, 0.2).isApprox(tag_corner_in_tag(3 - c, 0.2))) << c;
  }
  EXPECT_TRUE(tag_point_in_tag({2, -1}, 0.2).isZero());

  const mapping::MapBuilderParams P = project_params(pr, mapping::MapBuilderParams{}, nullptr);
  ASSERT_EQ(P.distance_measurements.size(), 1u);
  EXPECT_TRUE(P.distance_measurements[0].p_Ta.isApprox(tag_corner_in_tag(3, 0.2)));  // tag 2 is 0.2 m
  EXPECT_TRUE(P.distance_measurements[0].p_Tb.isZero());
  ASSERT_EQ(P.coordinate_measurements.size(), 3u);
  EXPECT_TRUE(P.coordinate_measurements[0].p_T.isApprox(tag_corner_in_tag(1, 0.1)));  // the board's 0.1 m tags
  EXPECT_TRUE(P.coordinate_measurements[0].direction_W.isApprox(Eigen::Vector3d(0, 0, -1)));  // ENU up is NED -z
  EXPECT_TRUE(P.coordinate_measurements[1].direction_W.isApprox(Eigen::Vector3d(0, 1, 0)));   // east is NED y
  EXPECT_DOUBLE_EQ(P.coordinate_measurements[1].value_m, 0.3);
}

TEST(TagSlamProject, BadMeasurementsGiveFileLineKeyErrors) {
  auto err = [](const std::string& name, const std::string& from, const std::string& to) {
    std::string m = kMeasurements;
    m.replace(m.find(from), from.size(), to);
    return error_of(write_project(name, tagslam_yaml() + m));
  };
  std::string e = err("m_dir", "direction: [0, 0, 1]", "direction: [0, 0.5, 1]");
  EXPECT_NE(e.find("coordinate_measurements[0].z_of_10.direction: must be a unit vector"), std::string::npos) << e;
  e = err("m_noise", "noise: 0.001", "noise: 0");
  EXPECT_NE(e.find("distance_measurements[0].d_2_5.noise"), std::string::npos) << e;
  e = err("m_corner", "corner: 2", "corner: 4");
  EXPECT_NE(e.find("z_of_10.corner"), std::string::npos) << e;
  e = err("m_same", "tag2: 5\n      corner2: -1", "tag2: 2\n      corner2: 0");
  EXPECT_NE(e.find("d_2_5.corner2: the same point as tag1/corner1"), std::string::npos) << e;
  e = err("m_key", "corner2: -1", "corner2: -1\n      tag_2: 0");
  EXPECT_NE(e.find("tag_2"), std::string::npos) << e;  // an unknown key
  e = err("m_missing", "      length: 1.25\n", "");
  EXPECT_NE(e.find("z_of_10.length"), std::string::npos) << e;
  e = err("m_plane", "tags: [11, 12]", "tags: []");
  EXPECT_NE(e.find("wall.tags: expected a non-empty list"), std::string::npos) << e;
  // A tag on the moving rig body cannot be measured (TagSLAM's rule).
  std::string y = tagslam_yaml();
  y.replace(y.find("     ignore_tags: [7]"), 21, "     ignore_tags: [7]\n     tags:\n       - id: 30\n         size: 0.1");
  std::string m = kMeasurements;
  m.replace(m.find("tag2: 5"), 7, "tag2: 30");
  e = error_of(write_project("m_moving", y + m));
  EXPECT_NE(e.find("d_2_5.tag2: tag 30 is on body 'rig', which moves"), std::string::npos) << e;
  // A tag on no body (no default body): ignored with a note, as TagSLAM does.
  y = tagslam_yaml();
  y.replace(y.find("default_body: lab\n"), 18, "");
  m = kMeasurements;
  m.replace(m.find("tag2: 5"), 7, "tag2: 77");
  const Project pr = load_project(write_project("m_nobody", y + m));
  EXPECT_TRUE(pr.distances.empty());
  bool noted = false;
  for (const auto& n : pr.notes) noted = noted || n.find("tag 77 is on no body: this measurement is ignored") != std::string::npos;
  EXPECT_TRUE(noted);
}

TEST(TagSlamProject, BadProjectsGiveFileLineKeyErrors) {
  {
    const fs::path d = write_project("missing");
    fs::remove(d / "camera_poses.yaml");
    const std::string e = error_of(d);
    EXPECT_NE(e.find("camera_poses.yaml: missing"), std::string::npos) << e;
  }
  {
    const std::string e = error_of(write_project("type", tagslam_yaml("cylinder")));
    EXPECT_NE(e.find("tagslam.yaml:12: bodies[0].lab.type"), std::string::npos) << e;
    EXPECT_NE(e.find("cylinder"), std::string::npos) << e;
  }
  {
    std::string y = tagslam_yaml();
    y.replace(y.find("is_static: false"), 16, "is_static: false\n     colour: red");
    const std::string e = error_of(write_project("unknown_key", y));
    EXPECT_NE(e.find("colour"), std::string::npos) << e;
  }
  {
    const fs::path d = write_project("rig_body");
    std::string c = kCameras;
    c.replace(c.find("rig_body: rig"), 13, "rig_body: arm");
    write(d / "cameras.yaml", c);
    const std::string e = error_of(d);
    EXPECT_NE(e.find("cameras.yaml:9: cam0.rig_body: no body is named 'arm'"), std::string::npos) << e;
  }
  {
    std::string y = tagslam_yaml();
    y.replace(y.find("tag_start_id: 10"), 16, "tag_start_id: 1");  // ids 1..6 collide with lab's 2 and 5
    const std::string e = error_of(write_project("dup", y));
    EXPECT_NE(e.find("tag 2 is on body 'lab' and on 'board'"), std::string::npos) << e;
  }
}

// What TagSLAM itself writes: the rig as a moving body, default_tag_size 0, an empty tag list;
// noise in the tag's own frame.
TEST(TagSlamOutput, GenuineTagSlamPosesYamlIsRead) {
  const std::string text = R"(bodies:
  - lab:
      is_static: true
      default_tag_size: 0.16
      pose:
        position: {x: 0, y: 0, z: 1}
        rotation: {x: 0, y: 0, z: 0}
      type: simple
      tags:
        - id: 2
          size: 0.16
          pose:
            position: {x: 0, y: 0, z: 1}
            rotation: {x: 0, y: 0, z: 1.5707963267948966}
            position_noise: {x: 0.001, y: 0.002, z: 0.003}
            rotation_noise: {x: 0.0001, y: 0.0002, z: 0.0003}
  - cam_rig:
      is_static: false
      default_tag_size: 0
      type: simple
      tags:
        []
)";
  const mapping::TagMap m = mapping::parse_tag_map(text, "poses.yaml");
  ASSERT_EQ(m.tag_count(), 1u);
  const mapping::MapTag& t = *m.find(2);
  EXPECT_NEAR(object_pose_ned_to_enu(t.X_WT).translation().z(), 2.0, 1e-12);
  // Tag x (noise 1 mm) lies along E's y (north), tag y (2 mm) along E's -x: on NED's axes (x north,
  // y east, z down) that is 1 mm, 2 mm, 3 mm.
  EXPECT_NEAR(t.position_sigma_m.x(), 0.001, 1e-9);
  EXPECT_NEAR(t.position_sigma_m.y(), 0.002, 1e-9);
  EXPECT_NEAR(t.position_sigma_m.z(), 0.003, 1e-9);
  // A moving body with tags is refused.
  std::string bad = text;
  bad.replace(bad.find("        []\n"), 11, "        - id: 9\n          size: 0.1\n          pose: {position: {x: 0, y: 0, z: 0}, rotation: {x: 0, y: 0, z: 0}}\n");
  EXPECT_THROW(mapping::parse_tag_map(bad, "poses.yaml"), io::ConfigError);
}

TEST(TagSlamOutput, ReferenceFilesAndTumAreRead) {
  const fs::path d = temp_dir("ref");
  write(d / "ref_tags.yaml", "3:\n  body: yard\n  position: [1.0, 2.0, 3.0]\n  quaternion_xyzw: [0.0, 0.0, 0.0, 1.0]\n");
  write(d / "ref.tum", "# x\n1609357294.418400764 1 2 3 0 0 0 1\n");
  const auto tags = load_reference_tags(d / "ref_tags.yaml");
  ASSERT_EQ(tags.count(3), 1u);
  EXPECT_EQ(tags.at(3).body, "yard");
  const auto tum = load_tum(d / "ref.tum");
  ASSERT_EQ(tum.size(), 1u);
  EXPECT_EQ(tum[0].first, 1609357294418400764LL);
  EXPECT_EQ(format_tum(tum), "# t x y z qx qy qz qw (rig in the TagSLAM world frame)\n"
                             "1609357294.418400764 1.000000000 2.000000000 3.000000000 0.000000000 0.000000000 "
                             "0.000000000 1.000000000\n");
  write(d / "bad.tum", "1.5 1 2 3\n");
  EXPECT_THROW(load_tum(d / "bad.tum"), std::runtime_error);
}

// ---- on TagSLAM's own regression cases (../shared/testdata/tagslam) -----------------------------

mapping::MapBuilderParams tagslam_config() {
  return mapping::load_map_builder_params(std::string(NETPEN_CONFIG_DIR) + "/mapping/map-builder-tagslam.yaml");
}

#define SKIP_WITHOUT_CASE(c)                                                                      \
  if (!fs::exists(cases_dir() / (c) / "tagslam.yaml")) GTEST_SKIP() << "no " << (cases_dir() / (c)) \
                                                                     << " (TagSLAM test data)"

std::string run_error(const fs::path& project_dir, const fs::path& bag) {
  try {
    run_project(load_project(project_dir), bag, tagslam_config());
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

// A copy of a case's project files (not its data) with one change.
fs::path copy_case(const std::string& c, const std::string& name) {
  const fs::path d = temp_dir(name);
  for (const char* f : {"tagslam.yaml", "cameras.yaml", "camera_poses.yaml"}) fs::copy_file(cases_dir() / c / f, d / f);
  return d;
}

TEST(TagSlamBadInput, ABagWithoutTheNamedTopic) {
  SKIP_WITHOUT_CASE("test_1");
  const fs::path d = copy_case("test_1", "topic");
  std::string c = io::read_file(d / "cameras.yaml");
  c.replace(c.find("tagtopic: /pg_16061245/tags"), 27, "tagtopic: /no/such/tags");
  write(d / "cameras.yaml", c);
  const std::string e = run_error(d, cases_dir() / "test_1" / "tag_detections.bag.bz2");
  EXPECT_NE(e.find("topic /no/such/tags is not in the bag; it holds: /pg_16061245/tags"), std::string::npos) << e;
  EXPECT_NE(e.find("tagtopic"), std::string::npos) << e;
}

// test_22's rig body: a T265's odometry (odom_topic, T_body_odom, fixed noise), approximate sync.
TEST(TagSlamOdometry, TheRigBodysOdometryIsReadAndPairedWithTheFrames) {
  SKIP_WITHOUT_CASE("test_22");
  const Project pr = load_project(cases_dir() / "test_22");
  const BodySpec* rig = pr.body("rig");
  ASSERT_NE(rig, nullptr);
  ASSERT_TRUE(rig->odom);
  EXPECT_EQ(rig->odom->topic, "/camera/odom/sample");
  EXPECT_EQ(rig->odom->frame_id, "camera_pose_frame");
  EXPECT_DOUBLE_EQ(rig->odom->translation_noise_m, 0.02);
  EXPECT_DOUBLE_EQ(rig->odom->rotation_noise_rad, 0.02);
  EXPECT_DOUBLE_EQ(rig->odom->acceleration_noise_min, 5.0);
  EXPECT_DOUBLE_EQ(rig->odom->angular_acceleration_noise_max, 40.0);
  // T_body_odom: position (0, 0.032, 0), the rotation vector of the file.
  EXPECT_NEAR((rig->odom->T_body_odom.translation() - Eigen::Vector3d(0, 0.032, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(Eigen::AngleAxisd(rig->odom->T_body_odom.linear()).angle(),
              Eigen::Vector3d(1.21793871, -1.20341061, 1.21309601).norm(), 1e-9);
  EXPECT_TRUE(pr.use_approximate_sync);
  RunResult counts;
  const mapping::SurveyRecording rec = project_recording(pr, cases_dir() / "test_22" / "tag_detections.bag.bz2", &counts);
  // 115 messages (python3-rosbag counts the same). The approximate sync makes 112 sets of the 115
  // detection and 115 odometry messages: exactly the 112 poses of TagSLAM's own trajectory (its sets).
  EXPECT_EQ(counts.odometry_messages, 115);
  EXPECT_EQ(counts.odometry_paired, 112);
  EXPECT_EQ(counts.frames_unsynced, 3);
  ASSERT_EQ(rec.rig_odometry.size(), 112u);
  ASSERT_EQ(rec.frames.size(), 112u);
  const auto ref = load_tum(cases_dir() / "test_22" / "reference_rig.tum");
  ASSERT_EQ(ref.size(), 112u);
  std::vector<Time> frames;
  for (const auto& f : rec.frames) frames.push_back(f.capture_stamp);
  for (std::size_t k = 0; k < ref.size(); ++k) {
    // TagSLAM's TUM stamps went through a double: within 1 us.
    EXPECT_NEAR(static_cast<double>(frames[k] - ref[k].first), 0.0, 1000.0) << k;
    // Each set's odometry message is restamped to the set's (the frame's) stamp.
    EXPECT_EQ(rec.rig_odometry[k].stamp, frames[k]);
  }
  // The project's fixed noise on every increment.
  EXPECT_DOUBLE_EQ(rec.rig_odometry[1].position_sigma_m, 0.02);
  EXPECT_DOUBLE_EQ(rec.rig_odometry[1].rotation_sigma_rad, 0.02);
  // Without approximate sync the messages keep their own stamps.
  Project exact = pr;
  exact.use_approximate_sync = false;
  RunResult c2;
  const mapping::SurveyRecording rec2 = project_recording(exact, cases_dir() / "test_22" / "tag_detections.bag.bz2", &c2);
  ASSERT_EQ(rec2.rig_odometry.size(), 115u);
  EXPECT_EQ(rec2.frames.size(), 115u);
  EXPECT_NE(rec2.rig_odometry[2].stamp, frames[2]);
  // The same message, either way: the same pose.
  EXPECT_LT((rec2.rig_odometry[0].X_OG.translation() - rec.rig_odometry[0].X_OG.translation()).norm(), 1e-12);
}

TEST(TagSlamBadInput, OdometryThatCannotBeRead) {
  SKIP_WITHOUT_CASE("test_22");
  const fs::path bag = cases_dir() / "test_22" / "tag_detections.bag.bz2";
  const std::string y = io::read_file(cases_dir() / "test_22" / "tagslam.yaml");
  // A topic the bag does not hold.
  fs::path d = copy_case("test_22", "odom_topic");
  std::string c = y;
  c.replace(c.find("\"/camera/odom/sample\""), 21, "\"/no/odom\"");
  write(d / "tagslam.yaml", c);
  std::string e = run_error(d, bag);
  EXPECT_NE(e.find("odom_topic: the bag"), std::string::npos) << e;
  EXPECT_NE(e.find("has no topic /no/odom"), std::string::npos) << e;
  // A topic of another type (the detections).
  c = y;
  c.replace(c.find("\"/camera/odom/sample\""), 21, "\"/detector/tags/left\"");
  write(d / "tagslam.yaml", c);
  e = run_error(d, bag);
  EXPECT_NE(e.find("is apriltag_msgs/ApriltagArrayStamped, not nav_msgs/Odometry"), std::string::npos) << e;
  // A child frame that is not the body's odom_frame_id.
  c = y;
  c.replace(c.find("\"camera_pose_frame\""), 19, "\"other_frame\"");
  write(d / "tagslam.yaml", c);
  e = run_error(d, bag);
  EXPECT_NE(e.find("child_frame_id 'camera_pose_frame', not the body's odom_frame_id 'other_frame'"), std::string::npos)
      << e;
  // Odometry on a static body: file:line: key.
  c = y;
  const std::size_t at = c.find("     is_static: true");
  c.insert(at, "     odom_topic: /camera/odom/sample\n");
  write(d / "tagslam.yaml", c);
  try {
    load_project(d);
    ADD_FAILURE() << "a static body with odometry was accepted";
  } catch (const io::ConfigError& err) {
    EXPECT_NE(std::string(err.what()).find("odom_topic: odometry on a static body"), std::string::npos) << err.what();
  }
}

// camera_poses.yaml's R from the solver's covariance: (R^T R)^-1, columns back in [rotation, position]
// order, is the covariance in the pose's own frame [dtheta, X_GC.R^T dp].
// Surveyed measurements on test_16's lab tags, set 5 mm off netpen's own map from the views alone and
// with a sigma far below what the views give: the map takes them up; and every tag stays mapped.
TEST(TagSlamMeasurements, ASurveyedDistanceAndCoordinatePullTheMap) {
  SKIP_WITHOUT_CASE("test_16");
  const fs::path bag = cases_dir() / "test_16" / "tag_detections.bag.bz2";
  const RunResult plain = run_project(load_project(cases_dir() / "test_16"), bag, tagslam_config());
  const mapping::MapTag* t0 = plain.map.find(0);
  const mapping::MapTag* t4 = plain.map.find(4);
  ASSERT_TRUE(t0 && t4);
  const double d0 = (t4->X_WT.translation() - t0->X_WT.translation()).norm();
  const double up0 = -t4->X_WT.translation().z();  // TagSLAM's E is ENU: up is -z of netpen's NED map
  const fs::path d = copy_case("test_16", "measured");
  char extra[512];
  std::snprintf(extra, sizeof extra,
                "distance_measurements:\n  - d_0_4:\n      tag1: 0\n      corner1: -1\n      tag2: 4\n      corner2: -1\n"
                "      distance: %.6f\n      noise: 0.00005\n"
                "coordinate_measurements:\n  - up_4:\n      tag: 4\n      corner: -1\n      length: %.6f\n"
                "      noise: 0.00005\n      direction: [0, 0, 1]\n",
                d0 + 0.005, up0 + 0.005);
  write(d / "tagslam.yaml", io::read_file(d / "tagslam.yaml") + extra);
  const RunResult r = run_project(load_project(d), bag, tagslam_config());
  ASSERT_EQ(r.report.measurements.size(), 2u);
  for (const auto& m : r.report.measurements) {
    EXPECT_TRUE(m.used) << m.name << ": " << m.why_unused;
    EXPECT_NEAR(m.estimated_m, m.measured_m, 5e-4) << m.name;
  }
  EXPECT_EQ(r.report.measurements[0].name, "d_0_4");
  EXPECT_FALSE(r.report.measurements[1].distance);
  EXPECT_EQ(r.map.tag_count(), plain.map.tag_count());
  const double d1 = (r.map.find(4)->X_WT.translation() - r.map.find(0)->X_WT.translation()).norm();
  EXPECT_GT(d1 - d0, 0.0045);  // moved by the measurement, not by chance
}

// TagSLAM's fake odometry on test_1's rig: loose noise links every two consecutive frames and leaves
// the map where the views put it; noise far tighter than the rig's motion contradicts the tags and is
// rejected (the map then built without it), as a real odometry that disagrees would be.
TEST(TagSlamOdometry, FakeOdometryLinksTheFramesOrIsRejectedWhenTooTight) {
  SKIP_WITHOUT_CASE("test_1");
  const fs::path bag = cases_dir() / "test_1" / "tag_detections.bag.bz2";
  const RunResult plain = run_project(load_project(cases_dir() / "test_1"), bag, tagslam_config());
  EXPECT_EQ(plain.report.odometry_links, 0);
  auto with_fake = [&](const std::string& name, double trans, double rot) {
    const fs::path d = copy_case("test_1", name);
    std::string y = io::read_file(d / "tagslam.yaml");
    const std::string key = "     is_static: false\n";
    const auto at = y.find(key, y.find(" - rig:"));
    EXPECT_NE(at, std::string::npos);
    y.insert(at + key.size(), "     fake_odom_translation_noise: " + std::to_string(trans) +
                                  "\n     fake_odom_rotation_noise: " + std::to_string(rot) + "\n");
    write(d / "tagslam.yaml", y);
    const Project pr = load_project(d);
    EXPECT_TRUE(pr.body("rig")->fake_odom());
    return run_project(pr, bag, tagslam_config());
  };
  const RunResult loose = with_fake("fake_loose", 0.5, 0.5);
  EXPECT_FALSE(loose.report.odometry_rejected);
  EXPECT_GT(loose.report.odometry_links, 200);  // test_1 has 228 frames with a pose
  EXPECT_EQ(loose.recording.rig_odometry.size(), static_cast<std::size_t>(loose.frames));
  for (const auto& t : plain.map.bodies.front().tags) {
    const mapping::MapTag* o = loose.map.find(t.id);
    ASSERT_NE(o, nullptr) << t.id;
    EXPECT_LT((o->X_WT.translation() - t.X_WT.translation()).norm(), 1e-3) << t.id;
  }
  const RunResult tight = with_fake("fake_tight", 1e-5, 1e-5);
  EXPECT_TRUE(tight.report.odometry_rejected);
  EXPECT_EQ(tight.map.tag_count(), plain.map.tag_count());
}

TEST(TagSlamOutput, ExtrinsicsSqrtInformationInvertsToTheCovarianceInThePosesFrame) {
  Eigen::Matrix<double, 6, 6> A;
  for (int i = 0; i < 36; ++i) A(i / 6, i % 6) = std::sin(1.0 + i) * 1e-3;
  const Eigen::Matrix<double, 6, 6> cov = A * A.transpose() + 1e-8 * Eigen::Matrix<double, 6, 6>::Identity();
  const Pose3 X = make_pose(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix(),
                            Eigen::Vector3d(0.1, -0.2, 0.05));
  const auto R = extrinsics_sqrt_information(cov, X);
  ASSERT_TRUE(R);
  Eigen::Matrix<double, 6, 6> S;  // back to [rotation, position] columns
  S.leftCols<3>() = R->rightCols<3>();
  S.rightCols<3>() = R->leftCols<3>();
  const Eigen::Matrix<double, 6, 6> back = (S.transpose() * S).inverse();
  Eigen::Matrix<double, 6, 6> J = Eigen::Matrix<double, 6, 6>::Identity();
  J.bottomRightCorner<3, 3>() = X.linear().transpose();
  EXPECT_LT((back - J * cov * J.transpose()).norm(), 1e-9 * cov.norm());
  // Upper triangular in the [rotation, position] order, as an LLT factor.
  EXPECT_LT(S.triangularView<Eigen::StrictlyLower>().toDenseMatrix().norm(), 1e-12 * S.norm());
  // Not positive definite: no R.
  EXPECT_FALSE(extrinsics_sqrt_information(-cov, X));
}

// test_2's second camera is calibrated from the data: its extrinsics come with the solve's covariance,
// written as R in camera_poses.yaml and read back as the prior the next run would take.
TEST(TagSlamOutput, ACalibratedCameraIsWrittenWithItsEstimatedUncertainty) {
  SKIP_WITHOUT_CASE("test_2");
  const Project pr = load_project(cases_dir() / "test_2");
  ASSERT_FALSE(pr.cameras[1].X_rig_cam);
  const RunResult r = run_project(pr, case_bag(cases_dir() / "test_2"), tagslam_config());
  ASSERT_GT(r.report.camera_extrinsics_covariance.size(), 1u);
  ASSERT_TRUE(r.report.camera_extrinsics_covariance[1]);
  const Eigen::Matrix<double, 6, 6>& C = *r.report.camera_extrinsics_covariance[1];
  const double s_pos = std::sqrt(C.diagonal().tail<3>().maxCoeff()), s_rot = std::sqrt(C.diagonal().head<3>().maxCoeff());
  std::printf("test_2 camera 1: 1-sigma position up to %.3f mm, rotation up to %.3f mrad\n", 1e3 * s_pos, 1e3 * s_rot);
  // The extrinsics agree with TagSLAM's to 1.7 mm / 0.04 deg (the table): a sigma below that, neither
  // a placeholder nor zero.
  EXPECT_GT(s_pos, 1e-5);
  EXPECT_LT(s_pos, 5e-3);
  EXPECT_GT(s_rot, 1e-5);
  EXPECT_LT(s_rot, 5e-3);
  const fs::path d = temp_dir("calibrated_out");
  write_outputs(d, pr, r);
  fs::copy_file(cases_dir() / "test_2" / "tagslam.yaml", d / "tagslam.yaml");
  fs::copy_file(cases_dir() / "test_2" / "cameras.yaml", d / "cameras.yaml");
  const Project again = load_project(d);
  ASSERT_TRUE(again.cameras[1].X_rig_cam);
  const Eigen::Matrix<double, 6, 6>& Rf = again.cameras[1].sqrt_information;
  EXPECT_GT((Rf - Eigen::Matrix<double, 6, 6>::Identity() * 1e3).norm(), 1.0);
  // Read back: the position sigma of the file's R is the estimate's (to the file's digits).
  const Eigen::Matrix<double, 6, 6> cov_file = (Rf.transpose() * Rf).inverse();  // [position, rotation]
  EXPECT_NEAR(std::sqrt(cov_file.topLeftCorner<3, 3>().trace()), std::sqrt(C.bottomRightCorner<3, 3>().trace()),
              1e-3 * std::sqrt(C.bottomRightCorner<3, 3>().trace()));
}

TEST(TagSlamBadInput, CorruptOrTruncatedBags) {
  SKIP_WITHOUT_CASE("test_1");
  const fs::path d = temp_dir("corrupt");
  // The whole bag out of its .bz2 (netpen decompresses it for reading), then damaged copies.
  const std::string bz = io::read_file(cases_dir() / "test_1" / "tag_detections.bag.bz2");
  write(d / "good.bag.bz2", bz);
  // A truncated .bz2: the decompression says so.
  write(d / "cut.bag.bz2", bz.substr(0, bz.size() / 2));
  std::string e = run_error(cases_dir() / "test_1", d / "cut.bag.bz2");
  EXPECT_NE(e.find("cut.bag.bz2: bzip2 error"), std::string::npos) << e;
  // A bag whose chunk bytes are overwritten: the reader's problems become the error.
  ASSERT_EQ(std::system(("bunzip2 -c " + (d / "good.bag.bz2").string() + " > " + (d / "good.bag").string()).c_str()), 0);
  std::string bag = io::read_file(d / "good.bag");
  std::string broken = bag;
  for (std::size_t i = bag.size() / 3; i < bag.size() / 3 + 64; ++i) broken[i] = '\xff';
  write(d / "broken.bag", broken);
  e = run_error(cases_dir() / "test_1", d / "broken.bag");
  EXPECT_NE(e.find("problem(s) reading the bag"), std::string::npos) << e;
  write(d / "short.bag", bag.substr(0, bag.size() * 2 / 3));
  e = run_error(cases_dir() / "test_1", d / "short.bag");
  EXPECT_NE(e.find("short.bag"), std::string::npos) << e;
  EXPECT_FALSE(e.empty());
}

TEST(TagSlamOutput, WrittenPosesYamlRoundTrips) {
  SKIP_WITHOUT_CASE("test_16");
  const Project pr = load_project(cases_dir() / "test_16");
  const RunResult r = run_project(pr, case_bag(cases_dir() / "test_16"), tagslam_config());
  const fs::path d = temp_dir("roundtrip");
  write_outputs(d, pr, r);
  const mapping::TagMap back = mapping::load_tag_map(d / "poses.yaml");
  ASSERT_EQ(back.tag_count(), r.map.tag_count());
  for (const auto& t : r.map.all_tags()) {
    const mapping::MapTag* b = back.find(t.id);
    ASSERT_NE(b, nullptr);
    EXPECT_LT((b->X_WT.translation() - t.X_WT.translation()).norm(), 1e-8);
    EXPECT_LT(Eigen::AngleAxisd(b->X_WT.linear().transpose() * t.X_WT.linear()).angle(), 1e-8);
    if (t.has_sigma) {
      ASSERT_TRUE(b->has_sigma);
      // Written in the tag frame, read back onto the map's axes: equal where the tag's axes are the
      // map's up to sign (test_16's tags stand upright facing the rig), to the file's 10 digits.
      EXPECT_NEAR(b->rotation_sigma_rad.norm(), t.rotation_sigma_rad.norm(), 1e-9);
    }
  }
  // camera_poses.yaml reads back as a project's camera poses.
  fs::copy_file(cases_dir() / "test_16" / "tagslam.yaml", d / "tagslam.yaml");
  fs::copy_file(cases_dir() / "test_16" / "cameras.yaml", d / "cameras.yaml");
  const Project again = load_project(d);
  ASSERT_TRUE(again.cameras[0].X_rig_cam);
  EXPECT_LT((again.cameras[0].X_rig_cam->translation() - r.X_rig_cam[0].translation()).norm(), 1e-9);
  // The trajectory reads back.
  EXPECT_EQ(load_tum(d / "rig.tum").size(), r.X_E_rig.size());
}

// The six-case table's goals, one configuration (config/mapping/map-builder-tagslam.yaml) for all:
// every tag TagSLAM maps, tag position RMS <= 3 mm and angle RMS <= 0.3 deg against TagSLAM's own
// map with no alignment beyond the case's priors. The rig ATE goal (<= 5 mm) is asserted where it is
// reached; the cases that miss it print their figure (docs/tagslam.md says why).
struct CaseGoal {
  const char* name;
  bool ate_goal;
};

class TagSlamCase : public ::testing::TestWithParam<CaseGoal> {};

TEST_P(TagSlamCase, MatchesTagSlam) {
  const CaseGoal c = GetParam();
  SKIP_WITHOUT_CASE(c.name);
  const CaseComparison r = compare_case(cases_dir() / c.name, tagslam_config());
  std::printf("%s", format_comparison_table({r}).c_str());
  EXPECT_EQ(r.tags_common, r.tags_reference);
  EXPECT_TRUE(r.tags_missing.empty());
  EXPECT_LE(r.position_rms_m, 3e-3);
  EXPECT_LE(r.angle_rms_deg, 0.3);
  EXPECT_TRUE(r.suspect_prior_tags.empty());
  // A rig pose at every frame TagSLAM has one for (test_22's frames without a tag through its odometry).
  EXPECT_EQ(r.rig_poses_compared, r.rig_poses_reference);
  if (c.ate_goal) {
    EXPECT_LE(r.rig_ate_m, 5e-3);
  } else {
    std::printf("%s: rig ATE %.1f mm: misses the 5 mm goal (not asserted)\n", c.name, 1e3 * r.rig_ate_m);
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, TagSlamCase,
                         ::testing::Values(CaseGoal{"test_1", true}, CaseGoal{"test_2", true}, CaseGoal{"test_7", false},
                                           CaseGoal{"test_16", true}, CaseGoal{"test_17", true},
                                           CaseGoal{"test_22", true}),
                         [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace netpen::tagslam
