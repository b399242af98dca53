#include "netpen/io/tum.hpp"

#include <array>
#include <charconv>

#include "netpen/core/frames.hpp"

namespace netpen::io {

void append_tum_line(std::string& out, double t_s, const Pose3& X_WB) {
  const Pose3 T = body_pose_ned_to_enu(X_WB);
  const Eigen::Quaterniond q(T.linear());
  // std::to_chars(fixed, p) is printf's %.pf, byte for byte, without printf's per-call parsing.
  std::array<char, 256> line{};
  char* p = line.data();
  char* const end = line.data() + line.size() - 2;
  const std::array<double, 8> v{t_s, T.translation().x(), T.translation().y(), T.translation().z(), q.x(), q.y(), q.z(),
                                q.w()};
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i) *p++ = ' ';
    p = std::to_chars(p, end, v[i], std::chars_format::fixed, i < 4 ? 6 : 9).ptr;
  }
  *p++ = '\n';
  out.append(line.data(), p);
}

}  // namespace netpen::io
