#pragma once
// Test helpers over any message type's fields(): fill() gives every field a distinct, non-trivial value
// (sequences of 1..3 elements, images of a few bytes); to_json() writes the values for the
// independent decoder to compare against.
#include <cmath>
#include <cstdint>
#include <string>
#include <type_traits>

#include <nlohmann/json.hpp>

#include "netpen/ros2msg/messages.hpp"

namespace netpen::ros2msg::test {

template <class T>
void fill(T& v, std::uint32_t& k) {
  ++k;
  if constexpr (std::is_same_v<T, bool>) {
    v = (k % 2) == 1;
  } else if constexpr (std::is_integral_v<T>) {
    if constexpr (std::is_signed_v<T>) v = static_cast<T>((k % 2 ? -1 : 1) * static_cast<std::int64_t>(k * 7 % 100 + 1));
    else v = static_cast<T>(k * 13 % 200 + 1);
  } else if constexpr (std::is_floating_point_v<T>) {
    v = static_cast<T>((k % 2 ? -1.0 : 1.0) * (k * 0.375 + 0.0625));
  } else if constexpr (std::is_same_v<T, std::string>) {
    v = "field_" + std::to_string(k);
  } else if constexpr (detail::is_vector<T>::value) {
    v.resize(k % 3 + 1 + (std::is_same_v<typename T::value_type, std::uint8_t> ? 5 : 0));
    for (auto& e : v) fill(e, k);
  } else if constexpr (detail::is_array<T>::value) {
    for (auto& e : v) fill(e, k);
  } else {
    T::fields(v, [&k](const char*, auto& f, auto...) { fill(f, k); });
  }
}

template <class T>
T filled(std::uint32_t seed = 0) {
  T t{};
  fill(t, seed);
  return t;
}

template <class T>
nlohmann::json to_json(const T& v) {
  if constexpr (std::is_arithmetic_v<T> || std::is_same_v<T, std::string>) {
    return v;
  } else if constexpr (detail::is_vector<T>::value || detail::is_array<T>::value) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& e : v) a.push_back(to_json(e));
    return a;
  } else {
    nlohmann::json o = nlohmann::json::object();
    T::fields(v, [&o](const char* name, const auto& f, auto...) { o[name] = to_json(f); });
    return o;
  }
}

}  // namespace netpen::ros2msg::test
