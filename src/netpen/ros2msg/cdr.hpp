#pragma once
// CDR as ROS 2 puts it on the wire and in rosbag2 files: XCDR1 ("plain CDR"), little-endian, after the
// 4-byte encapsulation header 00 01 00 00. Each primitive is aligned to its size (doubles and 64-bit
// integers to 8), counted from the byte after the header; a string is uint32 length (with its NUL),
// the bytes and a NUL; a sequence is uint32 count and the elements; a fixed array is the elements.
//
// encode()/decode() work on any message type of this module (see std_msgs.hpp for the pattern: a
// struct with kTypeName and a fields() visitor). decode() never reads out of bounds and never
// allocates more than the input can hold; on malformed bytes it returns what is wrong and where.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace netpen::ros2msg {

// Marks a uint8 field whose ROS type is `byte` (the same bytes; only the schema text differs).
struct ByteTag {};
inline constexpr ByteTag kByte{};

// Outcome of decode(): ok, or what is wrong at which byte (counted from the start of the buffer,
// encapsulation header included).
struct CdrStatus {
  bool ok = true;
  std::size_t offset = 0;
  std::string what;
  explicit operator bool() const { return ok; }
  std::string message() const { return ok ? "ok" : "CDR byte " + std::to_string(offset) + ": " + what; }
};

class CdrWriter {
 public:
  // Clears `buffer` (keeping its capacity) and writes the encapsulation header. If `padding` is given,
  // the position of every alignment byte written is appended to it (for byte comparisons in tests).
  explicit CdrWriter(std::vector<std::uint8_t>& buffer, std::vector<std::size_t>* padding = nullptr);

  void align(std::size_t n) {
    const std::size_t rel = buf_.size() - kHeader;
    const std::size_t pad = (n - rel % n) % n;
    if (pad == 0) return;
    if (padding_)
      for (std::size_t i = 0; i < pad; ++i) padding_->push_back(buf_.size() + i);
    buf_.resize(buf_.size() + pad, 0);
  }
  template <class T>
  void put(T v) {
    static_assert(std::is_arithmetic_v<T>);
    align(sizeof(T));
    append(&v, sizeof v);
  }
  void put_string(std::string_view s) {
    put<std::uint32_t>(static_cast<std::uint32_t>(s.size() + 1));
    append(s.data(), s.size());
    buf_.push_back(0);
  }
  template <class T>
  void put_array(const T* p, std::size_t n) {  // primitive elements, aligned once
    static_assert(std::is_arithmetic_v<T> && !std::is_same_v<T, bool>);
    if (n == 0) return;
    align(sizeof(T));
    append(p, n * sizeof(T));
  }

  static constexpr std::size_t kHeader = 4;

 private:
  void append(const void* p, std::size_t n) {
    if (n == 0) return;
    const std::size_t at = buf_.size();
    buf_.resize(at + n);
    std::memcpy(buf_.data() + at, p, n);
  }
  std::vector<std::uint8_t>& buf_;
  std::vector<std::size_t>* padding_;
};

class CdrReader {
 public:
  // Checks the encapsulation header (CDR little-endian; big-endian and XCDR2 are reported as unsupported).
  explicit CdrReader(std::span<const std::uint8_t> bytes);

  bool ok() const { return status_.ok; }
  const CdrStatus& status() const { return status_; }
  std::size_t remaining() const { return bytes_.size() - pos_; }
  std::size_t position() const { return pos_; }
  void fail(std::string what) {
    if (!status_.ok) return;
    status_ = {false, pos_, std::move(what)};
    pos_ = bytes_.size();
  }

  void align(std::size_t n) {
    const std::size_t rel = pos_ - CdrWriter::kHeader;
    const std::size_t pad = (n - rel % n) % n;
    if (pad > remaining()) return fail("truncated (alignment padding)");
    pos_ += pad;
  }
  template <class T>
  void get(T& v) {
    static_assert(std::is_arithmetic_v<T>);
    if (!ok()) return;
    align(sizeof(T));
    if (sizeof(T) > remaining()) return fail("truncated: needs " + std::to_string(sizeof(T)) + " bytes");
    std::memcpy(&v, bytes_.data() + pos_, sizeof v);
    pos_ += sizeof v;
  }
  void get_bool(bool& v);
  void get_string(std::string& s);
  // A sequence count, checked so that count * min_element_bytes fits in what is left.
  bool get_count(std::uint32_t& n, std::size_t min_element_bytes);
  template <class T>
  void get_array(T* p, std::size_t n) {
    static_assert(std::is_arithmetic_v<T> && !std::is_same_v<T, bool>);
    if (!ok() || n == 0) return;
    align(sizeof(T));
    if (n > remaining() / sizeof(T)) return fail("truncated: array of " + std::to_string(n) + " elements");
    std::memcpy(p, bytes_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
  }

 private:
  std::span<const std::uint8_t> bytes_;
  std::size_t pos_ = 0;
  CdrStatus status_;
};

// ---- the generic part: one visitor per operation over a type's fields() ------------------------------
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

template <class T>
void write_value(CdrWriter& w, const T& v);
template <class T>
void read_value(CdrReader& r, T& v);
template <class T>
std::size_t min_bytes();

template <class T>
void write_value(CdrWriter& w, const T& v) {
  if constexpr (std::is_same_v<T, bool>) {
    w.put<std::uint8_t>(v ? 1 : 0);
  } else if constexpr (std::is_arithmetic_v<T>) {
    w.put(v);
  } else if constexpr (std::is_same_v<T, std::string>) {
    w.put_string(v);
  } else if constexpr (is_array<T>::value || is_vector<T>::value) {
    if constexpr (is_vector<T>::value) w.put<std::uint32_t>(static_cast<std::uint32_t>(v.size()));
    using E = typename T::value_type;
    if constexpr (is_primitive_v<E>) {
      w.put_array(v.data(), v.size());
    } else {
      for (const auto& e : v) write_value(w, e);
    }
  } else {
    T::fields(v, [&w](const char*, const auto& f, auto...) { write_value(w, f); });
  }
}

template <class T>
void read_value(CdrReader& r, T& v) {
  if constexpr (std::is_same_v<T, bool>) {
    r.get_bool(v);
  } else if constexpr (std::is_arithmetic_v<T>) {
    r.get(v);
  } else if constexpr (std::is_same_v<T, std::string>) {
    r.get_string(v);
  } else if constexpr (is_array<T>::value || is_vector<T>::value) {
    using E = typename T::value_type;
    if constexpr (is_vector<T>::value) {
      std::uint32_t n = 0;
      if (!r.get_count(n, min_bytes<E>())) return;
      v.resize(n);
    }
    if constexpr (is_primitive_v<E>) {
      r.get_array(v.data(), v.size());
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

// The fewest bytes one value of T takes (alignment ignored): the bound for sequence counts.
template <class T>
std::size_t min_bytes() {
  if constexpr (std::is_arithmetic_v<T>) {
    return sizeof(T);
  } else if constexpr (std::is_same_v<T, std::string>) {
    return 5;  // length and NUL
  } else if constexpr (is_vector<T>::value) {
    return 4;
  } else if constexpr (is_array<T>::value) {
    return std::tuple_size_v<T> * min_bytes<typename T::value_type>();
  } else {
    std::size_t n = 0;
    const T t{};
    T::fields(t, [&n](const char*, const auto& f, auto...) { n += min_bytes<std::decay_t<decltype(f)>>(); });
    return n;
  }
}
}  // namespace detail

// Serializes `msg` into `out` (cleared first; its capacity is reused).
template <class T>
void encode(const T& msg, std::vector<std::uint8_t>& out, std::vector<std::size_t>* padding = nullptr) {
  CdrWriter w(out, padding);
  detail::write_value(w, msg);
}

// Deserializes `bytes` into `msg`. Up to 7 trailing bytes after the message are accepted (some
// serializers pad the payload); more mean the bytes are not this type.
template <class T>
CdrStatus decode(std::span<const std::uint8_t> bytes, T& msg) {
  CdrReader r(bytes);
  if (r.ok()) detail::read_value(r, msg);
  if (r.ok() && r.remaining() > 7)
    r.fail(std::to_string(r.remaining()) + " bytes left after the end of " + std::string(T::kTypeName));
  return r.status();
}

}  // namespace netpen::ros2msg
