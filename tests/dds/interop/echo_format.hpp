#pragma once
// The one-line formats fastdds_echo and cyclone_echo print (and check_echo.py reads): the same text
// from both, so one check serves both stacks. Plain C++ over plain values (no DDS types).
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace echo {

struct Vec3 {
  double x, y, z;
};
struct Quat {
  double x, y, z, w;
};
struct Pose {
  Vec3 p;
  Quat q;
};
struct Transform {
  std::string parent, child;
  Vec3 t;
  Quat q;
};

inline void print_pose_fields(const Pose& p) {
  std::printf(" p=%.9g,%.9g,%.9g q=%.9g,%.9g,%.9g,%.9g", p.p.x, p.p.y, p.p.z, p.q.x, p.q.y, p.q.z, p.q.w);
}

inline void print_cov(const double* cov) {
  std::printf(" cov0=%.9g cov7=%.9g cov14=%.9g cov21=%.9g cov28=%.9g cov35=%.9g cov1=%.9g", cov[0], cov[7], cov[14], cov[21],
              cov[28], cov[35], cov[1]);
}

inline void print_odometry(const std::string& frame, const std::string& child, std::int32_t sec, std::uint32_t nsec,
                           const Pose& pose, const double* cov) {
  std::printf("odometry frame=%s child=%s stamp=%d.%09u", frame.c_str(), child.c_str(), sec, nsec);
  print_pose_fields(pose);
  print_cov(cov);
  std::printf("\n");
}

inline void print_pose(const std::string& frame, const Pose& pose, const double* cov) {
  std::printf("pose frame=%s", frame.c_str());
  print_pose_fields(pose);
  print_cov(cov);
  std::printf("\n");
}

inline void print_tf(const std::string& what, const std::vector<Transform>& ts) {
  std::printf("%s n=%zu", what.c_str(), ts.size());
  for (const Transform& t : ts) {
    std::printf(" %s>%s:%.9g,%.9g,%.9g/%.9g,%.9g,%.9g,%.9g", t.parent.c_str(), t.child.c_str(), t.t.x, t.t.y, t.t.z, t.q.x,
                t.q.y, t.q.z, t.q.w);
  }
  std::printf("\n");
}

// FNV-1a (32 bit) over the pixels: a checksum any reader can recompute.
inline std::uint32_t fnv1a(const std::uint8_t* p, std::size_t n) {
  std::uint32_t h = 2166136261u;
  for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 16777619u;
  return h;
}

inline void print_image(const std::string& frame, std::uint32_t width, std::uint32_t height, const std::string& encoding,
                        std::uint32_t step, const std::uint8_t* data, std::size_t n) {
  std::printf("image frame=%s %ux%u encoding=%s step=%u bytes=%zu fnv1a=%08x\n", frame.c_str(), width, height,
              encoding.c_str(), step, n, fnv1a(data, n));
}

}  // namespace echo
