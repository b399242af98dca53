#pragma once
// The `ros2msg` schema text of a message type, as MCAP files store it: the type's own definition, then
// each type it uses (depth first, each once) after a line of 80 '=' and "MSG: pkg/Type". Definitions
// are in the normalized form rosbags writes: constants and fields only, no comments, no default
// values, fully qualified type names. (rosbag2 copies the .msg files with their comments; a ROS 2
// reader parses both the same way.)
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "netpen/ros2msg/cdr.hpp"

namespace netpen::ros2msg {

template <class T>
concept MessageType = requires { T::kTypeName; };

namespace detail {

// "geometry_msgs/msg/Pose" -> "geometry_msgs/Pose"
inline std::string short_type_name(std::string_view full) {
  const auto slash = full.find("/msg/");
  return slash == std::string_view::npos ? std::string(full)
                                         : std::string(full.substr(0, slash)) + "/" + std::string(full.substr(slash + 5));
}

template <class T>
std::string field_type_name() {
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
  else if constexpr (is_vector<T>::value) return field_type_name<typename T::value_type>() + "[]";
  else if constexpr (is_array<T>::value)
    return field_type_name<typename T::value_type>() + "[" + std::to_string(std::tuple_size_v<T>) + "]";
  else return short_type_name(T::kTypeName);
}

template <class T>
struct element {
  using type = T;
};
template <class T, class A>
struct element<std::vector<T, A>> {
  using type = T;
};
template <class T, std::size_t N>
struct element<std::array<T, N>> {
  using type = T;
};

template <MessageType T>
void emit_definition(std::string& out, std::vector<std::string_view>& seen) {
  if constexpr (requires { T::kConstants; }) out += T::kConstants;
  const T t{};
  T::fields(t, [&out](const char* name, const auto& f, auto... tag) {
    using F = std::decay_t<decltype(f)>;
    if constexpr (sizeof...(tag) > 0) out += "byte";  // ByteTag: a uint8 that ROS calls byte
    else out += field_type_name<F>();
    out += ' ';
    out += name;
    out += '\n';
  });
  T::fields(t, [&out, &seen](const char*, const auto& f, auto...) {
    using E = typename element<std::decay_t<decltype(f)>>::type;
    if constexpr (MessageType<E>) {
      for (const std::string_view s : seen)
        if (s == E::kTypeName) return;
      seen.push_back(E::kTypeName);
      out += std::string(80, '=');
      out += "\nMSG: ";
      out += short_type_name(E::kTypeName);
      out += '\n';
      emit_definition<E>(out, seen);
    }
  });
}

}  // namespace detail

template <MessageType T>
std::string schema_text() {
  std::string out;
  std::vector<std::string_view> seen;
  detail::emit_definition<T>(out, seen);
  return out;
}

}  // namespace netpen::ros2msg
