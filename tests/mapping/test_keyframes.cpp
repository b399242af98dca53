// internal/keyframes.hpp: the keyframe rule on a constructed sequence of epochs, one case per
// clause of the rule.
#include <vector>

#include <gtest/gtest.h>

#include "netpen/core/angles.hpp"
#include "netpen/core/pose.hpp"
#include "netpen/core/time.hpp"
#include "netpen/mapping/internal/keyframes.hpp"

namespace netpen::mapping::internal {
namespace {

class KeyframeSequence {
 public:
  // One epoch at t seconds with the given (tag id, camera, X_CT) observations.
  struct View {
    int id;
    int camera;
    Pose3 X_CT;
  };
  void add(double t, const std::vector<View>& views) {
    Epoch e;
    e.stamp = from_seconds(t);
    for (const View& v : views) {
      Obs o;
      o.epoch = static_cast<int>(epochs.size());
      o.ro.id = v.id;
      o.ro.camera = v.camera;
      for (auto& u : o.ro.ideal_px) u.setZero();  // unread by the rule; set so that copies are defined
      for (auto& w : o.ro.W) w.setIdentity();
      o.ro.cand.count = 2;
      o.ro.cand.X_CT = {v.X_CT, Pose3::Identity()};  // only the best candidate counts
      e.obs.push_back(static_cast<int>(obs.size()));
      obs.push_back(o);
    }
    epochs.push_back(e);
  }
  std::vector<bool> select(const KeyframeRule& rule) {
    select_keyframes(rule, obs, &epochs);
    std::vector<bool> out;
    for (const Epoch& e : epochs) out.push_back(e.keyframe);
    return out;
  }
  std::vector<Epoch> epochs;
  std::vector<Obs> obs;
};

// X_CT of a tag at X_RT, seen by the camera moved to x along its own x axis and turned
// by yaw about its y axis (X_RC): the rule's X_CkCe is then the camera's own relative motion.
Pose3 seen_from(double x, double yaw_deg, const Pose3& X_RT) {
  const Pose3 X_RC = make_pose(Eigen::AngleAxisd(deg_to_rad(yaw_deg), Eigen::Vector3d::UnitY()).toRotationMatrix(),
                                    Eigen::Vector3d(x, 0, 0));
  return X_RC.inverse() * X_RT;
}
const Pose3 kTag1 = make_pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 2));
const Pose3 kTag2 = make_pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(1, 0, 2));
const Pose3 kTag3 = make_pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(-1, 0, 2));

TEST(Keyframes, EachClauseOfTheRule) {
  const KeyframeRule rule{0.10, 10.0, 5.0};  // 10 cm, 10 deg, 5 s
  KeyframeSequence s;
  s.add(0.0, {{1, 0, seen_from(0.00, 0, kTag1)}});                               // 0: first epoch
  s.add(0.1, {{1, 0, seen_from(0.05, 0, kTag1)}});                               // 1: 5 cm: no
  s.add(0.2, {{1, 0, seen_from(0.15, 0, kTag1)}});                               // 2: 15 cm from 0: yes
  s.add(0.3, {{1, 0, seen_from(0.20, 5, kTag1)}});                               // 3: 5 cm, 5 deg from 2: no
  s.add(0.4, {{1, 0, seen_from(0.15, 12, kTag1)}});                              // 4: 12 deg from 2: yes
  s.add(0.5, {{1, 0, seen_from(0.15, 12, kTag1)}, {2, 0, seen_from(0.15, 12, kTag2)}});  // 5: new tag 2
  s.add(0.6, {{2, 0, seen_from(0.15, 12, kTag2)}});                              // 6: still: no
  s.add(0.7, {{3, 0, seen_from(0.15, 12, kTag3)}});                              // 7: new tag 3: yes
  s.add(0.8, {{2, 0, seen_from(0.15, 12, kTag2)}, {3, 0, seen_from(0.15, 12, kTag3)}});  // 8: new pair
  s.add(0.9, {{3, 0, seen_from(0.15, 12, kTag3)}, {2, 0, seen_from(0.15, 12, kTag2)}});  // 9: no
  s.add(6.0, {{2, 0, seen_from(0.15, 12, kTag2)}});                              // 10: 5.2 s after 8: yes
  s.add(6.1, {{2, 1, seen_from(0.15, 12, kTag2)}});                              // 11: only via camera 1
  s.add(6.2, {{2, 1, seen_from(0.17, 12, kTag2)}});                              // 12: 2 cm: no
  const std::vector<bool> expected{true, false, true, false, true, true, false,
                                   true, true, false, true, true, false};
  EXPECT_EQ(s.select(rule), expected);
}

TEST(Keyframes, MotionIsMeasuredFromTheLastKeyframeNotTheLastEpoch) {
  // 6 cm steps: each below 10 cm from its predecessor, but the second is 12 cm from the keyframe.
  KeyframeSequence s;
  for (int k = 0; k < 4; ++k) s.add(0.1 * k, {{1, 0, seen_from(0.06 * k, 0, kTag1)}});
  EXPECT_EQ(s.select({0.10, 10.0, 5.0}), (std::vector<bool>{true, false, true, false}));
}

TEST(Keyframes, TinyThresholdsMakeEveryMovingEpochAKeyframe) {
  KeyframeSequence s;
  for (int k = 0; k < 5; ++k) s.add(0.1 * k, {{4, 0, seen_from(0.001 * k, 0, kTag1)}});
  s.add(0.5, {{4, 0, seen_from(0.004, 0, kTag1)}});  // no motion from epoch 4
  EXPECT_EQ(s.select({1e-9, 1e-6, 100.0}), (std::vector<bool>{true, true, true, true, true, false}));
}

}  // namespace
}  // namespace netpen::mapping::internal
