#pragma once
// ROS 1 message types that netpen reads from ROS 1 bags, and their ROS 1 serialization.
//
// ROS 1 serialization (roscpp_serialization): little-endian, no alignment, no padding; a string is
// uint32 byte length + the bytes (no NUL); T[] is uint32 count + the elements; T[N] is the N elements;
// `time` and `duration` are uint32/int32 sec + uint32/int32 nsec.
//
// The types follow the pattern of ros2msg (a struct with kTypeName and a fields() visitor; see
// ros2msg/std_msgs.hpp), which lets one generic encoder, decoder and MD5 text generator serve them
// all. The leaf types geometry_msgs/Point, Quaternion and Vector3 are the same in ROS 1 and ROS 2 and
// are reused from ros2msg. ROS 1 sensor_msgs/CameraInfo names its matrices D, K, R, P (ROS 2: d, k,
// r, p); std_msgs/Header has a `seq` ROS 2 dropped.
//
// md5_text<T>() is the text genmsg hashes for a type's md5sum (genmsg/gentools.py compute_md5_text:
// constants, then one "type name" line per field, a message-typed field written as the MD5 of its
// type with any array suffix dropped; lines joined with '\n'); md5sum<T>() its MD5, which a bag's
// connection record must carry for netpen to decode it as T.
#include <array>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "netpen/bag/md5.hpp"
#include "netpen/ros2msg/geometry_msgs.hpp"

namespace netpen::bag::ros1 {

struct Time {  // ROS 1 builtin `time`
  static constexpr std::string_view kBuiltin = "time";
  std::uint32_t sec = 0;
  std::uint32_t nsec = 0;
  std::int64_t to_ns() const { return std::int64_t{sec} * 1'000'000'000 + nsec; }
};

namespace std_msgs {
struct Header {
  static constexpr std::string_view kTypeName = "std_msgs/Header";
  std::uint32_t seq = 0;
  Time stamp;
  std::string frame_id;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("seq", s.seq);
    v("stamp", s.stamp);
    v("frame_id", s.frame_id);
  }
};
}  // namespace std_msgs

namespace sensor_msgs {
struct RegionOfInterest {
  static constexpr std::string_view kTypeName = "sensor_msgs/RegionOfInterest";
  std::uint32_t x_offset = 0, y_offset = 0, height = 0, width = 0;
  bool do_rectify = false;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("x_offset", s.x_offset);
    v("y_offset", s.y_offset);
    v("height", s.height);
    v("width", s.width);
    v("do_rectify", s.do_rectify);
  }
};
struct Image {
  static constexpr std::string_view kTypeName = "sensor_msgs/Image";
  std_msgs::Header header;
  std::uint32_t height = 0;
  std::uint32_t width = 0;
  std::string encoding;
  std::uint8_t is_bigendian = 0;
  std::uint32_t step = 0;
  std::vector<std::uint8_t> data;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("header", s.header);
    v("height", s.height);
    v("width", s.width);
    v("encoding", s.encoding);
    v("is_bigendian", s.is_bigendian);
    v("step", s.step);
    v("data", s.data);
  }
};
struct CompressedImage {
  static constexpr std::string_view kTypeName = "sensor_msgs/CompressedImage";
  std_msgs::Header header;
  std::string format;
  std::vector<std::uint8_t> data;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("header", s.header);
    v("format", s.format);
    v("data", s.data);
  }
};
struct CameraInfo {
  static constexpr std::string_view kTypeName = "sensor_msgs/CameraInfo";
  std_msgs::Header header;
  std::uint32_t height = 0;
  std::uint32_t width = 0;
  std::string distortion_model;
  std::vector<double> D;
  std::array<double, 9> K{};
  std::array<double, 9> R{};
  std::array<double, 12> P{};
  std::uint32_t binning_x = 0;
  std::uint32_t binning_y = 0;
  RegionOfInterest roi;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("header", s.header);
    v("height", s.height);
    v("width", s.width);
    v("distortion_model", s.distortion_model);
    v("D", s.D);
    v("K", s.K);
    v("R", s.R);
    v("P", s.P);
    v("binning_x", s.binning_x);
    v("binning_y", s.binning_y);
    v("roi", s.roi);
  }
};
struct Imu {
  static constexpr std::string_view kTypeName = "sensor_msgs/Imu";
  std_msgs::Header header;
  ros2msg::geometry_msgs::Quaternion orientation;
  std::array<double, 9> orientation_covariance{};
  ros2msg::geometry_msgs::Vector3 angular_velocity;
  std::array<double, 9> angular_velocity_covariance{};
  ros2msg::geometry_msgs::Vector3 linear_acceleration;
  std::array<double, 9> linear_acceleration_covariance{};
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("header", s.header);
    v("orientation", s.orientation);
    v("orientation_covariance", s.orientation_covariance);
    v("angular_velocity", s.angular_velocity);
    v("angular_velocity_covariance", s.angular_velocity_covariance);
    v("linear_acceleration", s.linear_acceleration);
    v("linear_acceleration_covariance", s.linear_acceleration_covariance);
  }
};
struct FluidPressure {
  static constexpr std::string_view kTypeName = "sensor_msgs/FluidPressure";
  std_msgs::Header header;
  double fluid_pressure = 0;  // Pa
  double variance = 0;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("header", s.header);
    v("fluid_pressure", s.fluid_pressure);
    v("variance", s.variance);
  }
};
}  // namespace sensor_msgs

namespace nav_msgs {
// nav_msgs/Odometry (common_msgs); its nested geometry_msgs types have the same definitions in ROS 1
// and ROS 2, so ros2msg's serve here (the md5 of a nested type hashes its fields, not its name).
struct Odometry {
  static constexpr std::string_view kTypeName = "nav_msgs/Odometry";
  std_msgs::Header header;
  std::string child_frame_id;
  ros2msg::geometry_msgs::PoseWithCovariance pose;
  ros2msg::geometry_msgs::TwistWithCovariance twist;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("header", s.header);
    v("child_frame_id", s.child_frame_id);
    v("pose", s.pose);
    v("twist", s.twist);
  }
};
}  // namespace nav_msgs

// apriltag_msgs as TagSLAM's bags carry it (github.com/versatran01/apriltag_ros, the ROS 1 package
// TagSLAM's detector publishes; the definition text is inside every connection record of its bags).
namespace apriltag_msgs {
struct Apriltag {
  static constexpr std::string_view kTypeName = "apriltag_msgs/Apriltag";
  std::int32_t id = 0;
  std::string family;
  std::int32_t hamming = 0;
  std::int32_t border = 0;
  std::int32_t bits = 0;
  ros2msg::geometry_msgs::Point center;
  std::array<ros2msg::geometry_msgs::Point, 4> corners{};
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("id", s.id);
    v("family", s.family);
    v("hamming", s.hamming);
    v("border", s.border);
    v("bits", s.bits);
    v("center", s.center);
    v("corners", s.corners);
  }
};
struct ApriltagArrayStamped {
  static constexpr std::string_view kTypeName = "apriltag_msgs/ApriltagArrayStamped";
  std_msgs::Header header;
  std::vector<Apriltag> apriltags;
  template <class S, class V>
  static void fields(S& s, V&& v) {
    v("header", s.header);
    v("apriltags", s.apriltags);
  }
};
}  // namespace apriltag_msgs

// ---- serialization ----------------------------------------------------------------------------------

// Outcome of decode(): ok, or what is wrong at which byte of the message.
struct DecodeStatus {
  bool ok = true;
  std::size_t offset = 0;
  std::string what;
  explicit operator bool() const { return ok; }
  std::string message() const { return ok ? "ok" : "ROS 1 message byte " + std::to_string(offset) + ": " + what; }
};

namespace detail {
template <class T>
struct is_vector : std::false_type {};
template <class T, class A>
struct is_vector<std::vector<T, A>> : std::true_type {};
template <class T>
struct is_array : std::false_type {};
template <class T, std::size_t N>
struct is_array<std::array<T, N>> : std::true_type {};
template <class T>
inline constexpr bool is_primitive_v = std::is_arithmetic_v<T> && !std::is_same_v<T, bool>;

class Reader {
 public:
  explicit Reader(std::span<const std::uint8_t> b) : b_(b) {}
  bool ok() const { return st_.ok; }
  const DecodeStatus& status() const { return st_; }
  std::size_t remaining() const { return b_.size() - pos_; }
  void fail(std::string what) {
    if (!st_.ok) return;
    st_ = {false, pos_, std::move(what)};
    pos_ = b_.size();
  }
  void raw(void* p, std::size_t n) {
    if (!ok()) return;
    if (n > remaining()) return fail("truncated: needs " + std::to_string(n) + " bytes, " + std::to_string(remaining()) + " left");
    if (n) std::memcpy(p, b_.data() + pos_, n);
    pos_ += n;
  }
  // A length or count, checked so that n * min_element_bytes fits in what is left.
  bool count(std::uint32_t& n, std::size_t min_element_bytes) {
    raw(&n, 4);
    if (!ok()) return false;
    if (min_element_bytes > 0 && n > remaining() / min_element_bytes) {
      fail("count " + std::to_string(n) + " does not fit in the " + std::to_string(remaining()) + " bytes left");
      return false;
    }
    return true;
  }

 private:
  std::span<const std::uint8_t> b_;
  std::size_t pos_ = 0;
  DecodeStatus st_;
};

template <class T>
std::size_t min_bytes();

template <class T>
void write_value(std::vector<std::uint8_t>& out, const T& v) {
  auto append = [&out](const void* p, std::size_t n) {
    const std::size_t at = out.size();
    out.resize(at + n);
    if (n) std::memcpy(out.data() + at, p, n);
  };
  if constexpr (std::is_same_v<T, bool>) {
    out.push_back(v ? 1 : 0);
  } else if constexpr (std::is_arithmetic_v<T>) {
    append(&v, sizeof v);
  } else if constexpr (std::is_same_v<T, Time>) {
    append(&v.sec, 4);
    append(&v.nsec, 4);
  } else if constexpr (std::is_same_v<T, std::string>) {
    const auto n = static_cast<std::uint32_t>(v.size());
    append(&n, 4);
    append(v.data(), v.size());
  } else if constexpr (is_array<T>::value || is_vector<T>::value) {
    if constexpr (is_vector<T>::value) {
      const auto n = static_cast<std::uint32_t>(v.size());
      append(&n, 4);
    }
    if constexpr (is_primitive_v<typename T::value_type>) {
      append(v.data(), v.size() * sizeof(typename T::value_type));
    } else {
      for (const auto& e : v) write_value(out, e);
    }
  } else {
    T::fields(v, [&out](const char*, const auto& f, auto...) { write_value(out, f); });
  }
}

template <class T>
void read_value(Reader& r, T& v) {
  if constexpr (std::is_same_v<T, bool>) {
    std::uint8_t b = 0;
    r.raw(&b, 1);
    v = b != 0;
  } else if constexpr (std::is_arithmetic_v<T>) {
    r.raw(&v, sizeof v);
  } else if constexpr (std::is_same_v<T, Time>) {
    r.raw(&v.sec, 4);
    r.raw(&v.nsec, 4);
  } else if constexpr (std::is_same_v<T, std::string>) {
    std::uint32_t n = 0;
    if (!r.count(n, 1)) return;
    v.resize(n);
    r.raw(v.data(), n);
  } else if constexpr (is_array<T>::value || is_vector<T>::value) {
    using E = typename T::value_type;
    if constexpr (is_vector<T>::value) {
      std::uint32_t n = 0;
      if (!r.count(n, min_bytes<E>())) return;
      v.resize(n);
    }
    if constexpr (is_primitive_v<E>) {
      r.raw(v.data(), v.size() * sizeof(E));
    } else {
      for (auto& e : v) {
        if (!r.ok()) return;
        read_value(r, e);
      }
    }
  } else {
    T::fields(v, [&r](const char*, auto& f, auto...) {
      if (r.ok()) read_value(r, f);
    });
  }
}

template <class T>
std::size_t min_bytes() {
  if constexpr (std::is_arithmetic_v<T>) return sizeof(T);
  else if constexpr (std::is_same_v<T, Time>) return 8;
  else if constexpr (std::is_same_v<T, std::string> || is_vector<T>::value) return 4;
  else if constexpr (is_array<T>::value) return std::tuple_size_v<T> * min_bytes<typename T::value_type>();
  else {
    std::size_t n = 0;
    const T t{};
    T::fields(t, [&n](const char*, const auto& f, auto...) { n += min_bytes<std::decay_t<decltype(f)>>(); });
    return n;
  }
}

// "geometry_msgs/msg/Point" (a reused ros2msg leaf) -> "geometry_msgs/Point"
inline std::string ros1_type_name(std::string_view name) {
  const auto at = name.find("/msg/");
  return at == std::string_view::npos ? std::string(name)
                                      : std::string(name.substr(0, at)) + "/" + std::string(name.substr(at + 5));
}

template <class T>
struct element {
  using type = T;
  static std::string suffix() { return ""; }
};
template <class T, class A>
struct element<std::vector<T, A>> {
  using type = T;
  static std::string suffix() { return "[]"; }
};
template <class T, std::size_t N>
struct element<std::array<T, N>> {
  using type = T;
  static std::string suffix() { return "[" + std::to_string(N) + "]"; }
};

template <class T>
std::string builtin_name() {
  if constexpr (std::is_same_v<T, bool>) return "bool";
  else if constexpr (std::is_same_v<T, std::int8_t>) return "int8";
  else if constexpr (std::is_same_v<T, std::uint8_t>) return "uint8";
  else if constexpr (std::is_same_v<T, std::int16_t>) return "int16";
  else if constexpr (std::is_same_v<T, std::uint16_t>) return "uint16";
  else if constexpr (std::is_same_v<T, std::int32_t>) return "int32";
  else if constexpr (std::is_same_v<T, std::uint32_t>) return "uint32";
  else if constexpr (std::is_same_v<T, std::int64_t>) return "int64";
  else if constexpr (std::is_same_v<T, std::uint64_t>) return "uint64";
  else if constexpr (std::is_same_v<T, float>) return "float32";
  else if constexpr (std::is_same_v<T, double>) return "float64";
  else if constexpr (std::is_same_v<T, std::string>) return "string";
  else return std::string(T::kBuiltin);
}

template <class T>
concept Message = requires { T::kTypeName; };

template <Message T>
std::string md5_text();

template <Message T>
std::string md5sum_of() {
  return md5_hex(md5_text<T>());
}

template <Message T>
std::string md5_text() {
  std::string out;
  const T t{};
  T::fields(t, [&out](const char* name, const auto& f, auto...) {
    using F = std::decay_t<decltype(f)>;
    using E = typename element<F>::type;
    if (!out.empty()) out += '\n';
    if constexpr (Message<E>) out += md5sum_of<E>();
    else out += builtin_name<E>() + element<F>::suffix();
    out += ' ';
    out += name;
  });
  return out;
}

}  // namespace detail

template <class T>
void encode(const T& msg, std::vector<std::uint8_t>& out) {
  out.clear();
  detail::write_value(out, msg);
}

// Deserializes exactly `bytes` into msg: bytes left over mean the bytes are not this type.
template <class T>
DecodeStatus decode(std::span<const std::uint8_t> bytes, T& msg) {
  detail::Reader r(bytes);
  detail::read_value(r, msg);
  if (r.ok() && r.remaining() != 0)
    r.fail(std::to_string(r.remaining()) + " bytes left after the end of " + std::string(T::kTypeName));
  return r.status();
}

template <detail::Message T>
std::string md5_text() {
  return detail::md5_text<T>();
}
template <detail::Message T>
std::string md5sum() {
  return detail::md5sum_of<T>();
}

}  // namespace netpen::bag::ros1
