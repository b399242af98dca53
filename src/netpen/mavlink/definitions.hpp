#pragma once
// MAVLink message definitions as data, and what the wire format derives from them.
//
// A MessageDef lists a message's fields in XML order, as the MAVLink XML files define them. Everything
// else is computed from that list, at compile time where the table is constexpr:
//  - the wire order: the non-extension fields sorted by element size, largest first, stable (a float[4]
//    sorts as a float); then the extension fields in XML order, not sorted;
//  - each field's byte offset in the payload, the base length (non-extension fields) and the full length;
//  - CRC_EXTRA: the CRC of "NAME " and, for each non-extension field in wire order, "TYPE NAME " (the
//    element type; uint8_t_mavlink_version hashes as uint8_t) and the array length as one byte for an
//    array, folded to 8 bits as (crc & 0xFF) ^ (crc >> 8).
// The table itself is in message_table.hpp; it stores each message's published CRC_EXTRA, and
// compute_crc_extra() must reproduce it.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "netpen/mavlink/crc.hpp"

namespace netpen::mavlink {

enum class FieldType : std::uint8_t {
  kChar,
  kInt8,
  kUint8,
  kInt16,
  kUint16,
  kInt32,
  kUint32,
  kInt64,
  kUint64,
  kFloat,
  kDouble,
  kUint8MavlinkVersion,  // HEARTBEAT.mavlink_version: a uint8_t on the wire
};

constexpr std::size_t type_size(FieldType t) {
  switch (t) {
    case FieldType::kChar:
    case FieldType::kInt8:
    case FieldType::kUint8:
    case FieldType::kUint8MavlinkVersion: return 1;
    case FieldType::kInt16:
    case FieldType::kUint16: return 2;
    case FieldType::kInt32:
    case FieldType::kUint32:
    case FieldType::kFloat: return 4;
    case FieldType::kInt64:
    case FieldType::kUint64:
    case FieldType::kDouble: return 8;
  }
  return 0;
}

// The element type as the XML spells it ("uint8_t_mavlink_version" included).
constexpr std::string_view xml_type_name(FieldType t) {
  switch (t) {
    case FieldType::kChar: return "char";
    case FieldType::kInt8: return "int8_t";
    case FieldType::kUint8: return "uint8_t";
    case FieldType::kInt16: return "int16_t";
    case FieldType::kUint16: return "uint16_t";
    case FieldType::kInt32: return "int32_t";
    case FieldType::kUint32: return "uint32_t";
    case FieldType::kInt64: return "int64_t";
    case FieldType::kUint64: return "uint64_t";
    case FieldType::kFloat: return "float";
    case FieldType::kDouble: return "double";
    case FieldType::kUint8MavlinkVersion: return "uint8_t_mavlink_version";
  }
  return "";
}

// The element type as CRC_EXTRA hashes it.
constexpr std::string_view crc_type_name(FieldType t) {
  return t == FieldType::kUint8MavlinkVersion ? std::string_view("uint8_t") : xml_type_name(t);
}

struct FieldDef {
  std::string_view name;
  FieldType type = FieldType::kUint8;
  std::uint8_t array_length = 0;  // 0: a scalar; N: an array of N elements (char[N] is a string)
  bool extension = false;         // declared after <extensions/>
  constexpr std::size_t size() const { return type_size(type) * (array_length == 0 ? 1u : array_length); }
};

struct MessageDef {
  std::uint32_t id = 0;
  std::string_view name;
  std::uint8_t crc_extra = 0;        // as published; compute_crc_extra() must give the same
  std::span<const FieldDef> fields;  // XML order
};

inline constexpr std::size_t kMaxFields = 64;
inline constexpr std::size_t kMaxPayloadBytes = 255;

// The wire layout of one message.
struct MessageLayout {
  std::size_t field_count = 0;
  std::array<std::uint8_t, kMaxFields> wire_order{};  // wire_order[k]: XML index of the k-th field on the wire
  std::array<std::uint8_t, kMaxFields> offset{};      // offset[i]: payload offset of XML field i
  std::size_t base_length = 0;                        // bytes of the non-extension fields
  std::size_t max_length = 0;                         // bytes of all fields
  bool valid = false;  // false if the message has too many fields or a payload over 255 bytes
};

constexpr MessageLayout compute_layout(const MessageDef& def) {
  MessageLayout out;
  const std::size_t n = def.fields.size();
  if (n > kMaxFields) return out;
  out.field_count = n;
  std::size_t k = 0;
  // Non-extension fields, then a stable insertion sort by element size, descending.
  for (std::size_t i = 0; i < n; ++i) {
    if (!def.fields[i].extension) out.wire_order[k++] = static_cast<std::uint8_t>(i);
  }
  const std::size_t base_count = k;
  for (std::size_t a = 1; a < base_count; ++a) {
    const std::uint8_t moving = out.wire_order[a];
    const std::size_t moving_size = type_size(def.fields[moving].type);
    std::size_t b = a;
    while (b > 0 && type_size(def.fields[out.wire_order[b - 1]].type) < moving_size) {
      out.wire_order[b] = out.wire_order[b - 1];
      --b;
    }
    out.wire_order[b] = moving;
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (def.fields[i].extension) out.wire_order[k++] = static_cast<std::uint8_t>(i);
  }
  std::size_t offset = 0;
  for (std::size_t w = 0; w < n; ++w) {
    const std::size_t i = out.wire_order[w];
    if (w == base_count) out.base_length = offset;
    out.offset[i] = static_cast<std::uint8_t>(offset > 255 ? 255 : offset);
    offset += def.fields[i].size();
  }
  if (base_count == n) out.base_length = offset;
  out.max_length = offset;
  out.valid = offset <= kMaxPayloadBytes;
  return out;
}

constexpr std::uint8_t compute_crc_extra(const MessageDef& def) {
  const MessageLayout layout = compute_layout(def);
  std::uint16_t crc = kCrcInit;
  crc = crc_accumulate(def.name, crc);
  crc = crc_accumulate(std::uint8_t{' '}, crc);
  for (std::size_t w = 0; w < layout.field_count; ++w) {
    const FieldDef& f = def.fields[layout.wire_order[w]];
    if (f.extension) break;  // extensions come last on the wire and are not hashed
    crc = crc_accumulate(crc_type_name(f.type), crc);
    crc = crc_accumulate(std::uint8_t{' '}, crc);
    crc = crc_accumulate(f.name, crc);
    crc = crc_accumulate(std::uint8_t{' '}, crc);
    if (f.array_length != 0) crc = crc_accumulate(f.array_length, crc);
  }
  return static_cast<std::uint8_t>((crc & 0xFF) ^ (crc >> 8));
}

}  // namespace netpen::mavlink
