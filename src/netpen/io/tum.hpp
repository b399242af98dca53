#pragma once
// TUM trajectory lines (`t x y z qx qy qz qw`), the format evo and the TUM RGB-D tools read, in
// ROS's ENU `map` frame with an FLU `base_link` (REP-103/105): the pose given in netpen's NED/FRD is
// converted here (core/frames.hpp). Time with 6 decimals, position with 6 (um), quaternion with 9,
// each formatted as printf's %.Nf would, byte for byte.
#include <string>

#include "netpen/core/pose.hpp"

namespace netpen::io {

// Appends one line (with its newline) for the body pose X_WB (W = NED map, B = FRD body).
void append_tum_line(std::string& out, double t_s, const Pose3& X_WB);

}  // namespace netpen::io
