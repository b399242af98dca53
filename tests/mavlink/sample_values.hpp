#pragma once
// Deterministic, non-trivial field values for every typed message (tests and the interop tool):
// negative values for signed types, values above 2^31 / 2^53 for the wide unsigned ones, fractions
// for floats, text for char arrays. Field i, element j and `variant` choose the value.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>

#include "netpen/mavlink/messages.hpp"

namespace netpen::mavlink::testing {

template <class T>
T sample_element(std::size_t i, std::size_t j, int variant) {
  const auto k = static_cast<std::int64_t>(i * 7 + j * 3 + static_cast<std::size_t>(variant) * 11);
  if constexpr (std::is_same_v<T, float>) {
    return static_cast<float>(-2.75 + 0.3125 * static_cast<double>(k)) + 1.0e-3f * static_cast<float>(j + 1);
  } else if constexpr (std::is_same_v<T, double>) {
    return -2.75 + 0.3125 * static_cast<double>(k) + 1.0e-9;
  } else if constexpr (std::is_same_v<T, std::int8_t>) {
    return static_cast<std::int8_t>(-100 + k % 90);
  } else if constexpr (std::is_same_v<T, std::uint8_t>) {
    return static_cast<std::uint8_t>(250 - k % 200);
  } else if constexpr (std::is_same_v<T, std::int16_t>) {
    return static_cast<std::int16_t>(-30000 + 977 * (k % 60));
  } else if constexpr (std::is_same_v<T, std::uint16_t>) {
    return static_cast<std::uint16_t>(65000 - 613 * (k % 100));
  } else if constexpr (std::is_same_v<T, std::int32_t>) {
    return static_cast<std::int32_t>(-2000000000 + 123457 * k);
  } else if constexpr (std::is_same_v<T, std::uint32_t>) {
    return static_cast<std::uint32_t>(4000000000u - 54321u * static_cast<std::uint32_t>(k));
  } else if constexpr (std::is_same_v<T, std::int64_t>) {
    return static_cast<std::int64_t>(-4611686018427387904LL + 1000003LL * k);
  } else if constexpr (std::is_same_v<T, std::uint64_t>) {
    return 0xF123456789ABCDEFULL + 1000003ULL * static_cast<std::uint64_t>(k);
  } else {
    static_assert(std::is_same_v<T, char>);
    return static_cast<char>('a' + k % 26);
  }
}

template <class Member>
void fill_member(Member& m, std::size_t i, int variant, std::string_view name) {
  if constexpr (detail::ArrayTraits<Member>::kIsArray) {
    using E = typename detail::ArrayTraits<Member>::Element;
    if constexpr (std::is_same_v<E, char>) {
      set_text(m, "netpen " + std::string(name) + " #" + std::to_string(variant));
    } else {
      for (std::size_t j = 0; j < m.size(); ++j) m[j] = sample_element<E>(i, j, variant);
    }
  } else {
    m = sample_element<Member>(i, 0, variant);
  }
}

// Msg with every field (extensions included) set to a non-zero value.
template <class Msg>
Msg sample_message(int variant) {
  Msg msg{};
  std::size_t i = 0;
  Msg::for_each_field(msg, [&](std::string_view name, auto& member) { fill_member(member, i++, variant, name); });
  return msg;
}

// True if every field of a and b is equal (floats bit for bit).
template <class Msg>
bool same_fields(const Msg& a, const Msg& b) {
  bool same = true;
  std::array<const void*, kMaxFields> fields_b{};
  std::size_t n = 0;
  Msg::for_each_field(b, [&](std::string_view, const auto& member) { fields_b[n++] = &member; });
  std::size_t i = 0;
  Msg::for_each_field(a, [&](std::string_view, const auto& member) {
    using M = std::remove_cvref_t<decltype(member)>;
    same = same && std::memcmp(&member, fields_b[i++], sizeof(M)) == 0;
  });
  return same;
}

}  // namespace netpen::mavlink::testing
