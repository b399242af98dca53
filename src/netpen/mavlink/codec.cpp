#include "netpen/mavlink/codec.hpp"

#include <cstdio>

namespace netpen::mavlink {

EncodedFrame encode_frame(const FrameHeader& header, const MessageDef& def, std::span<const std::uint8_t> payload) {
  EncodedFrame out;
  std::size_t n = std::min(payload.size(), kMaxPayloadBytes);
  while (n > 1 && payload[n - 1] == 0) --n;  // MAVLink 2 truncation; the first byte stays
  std::uint8_t* b = out.bytes.data();
  b[0] = kStxV2;
  b[1] = static_cast<std::uint8_t>(n);
  b[2] = 0;  // incompat flags: unsigned
  b[3] = 0;  // compat flags
  b[4] = header.seq;
  b[5] = header.sysid;
  b[6] = header.compid;
  b[7] = static_cast<std::uint8_t>(def.id & 0xFF);
  b[8] = static_cast<std::uint8_t>((def.id >> 8) & 0xFF);
  b[9] = static_cast<std::uint8_t>((def.id >> 16) & 0xFF);
  std::copy_n(payload.begin(), n, b + kHeaderBytesV2);
  std::uint16_t crc = crc_accumulate(std::span<const std::uint8_t>(b + 1, kHeaderBytesV2 - 1 + n), kCrcInit);
  crc = crc_accumulate(def.crc_extra, crc);
  b[kHeaderBytesV2 + n] = static_cast<std::uint8_t>(crc & 0xFF);
  b[kHeaderBytesV2 + n + 1] = static_cast<std::uint8_t>(crc >> 8);
  out.size = kHeaderBytesV2 + n + kCrcBytes;
  return out;
}

namespace {

FieldScalar read_element(FieldType type, const std::uint8_t* p) {
  using detail::get_le;
  switch (type) {
    case FieldType::kChar:
    case FieldType::kUint8:
    case FieldType::kUint8MavlinkVersion: return std::uint64_t{p[0]};
    case FieldType::kInt8: return std::int64_t{get_le<std::int8_t>(p)};
    case FieldType::kInt16: return std::int64_t{get_le<std::int16_t>(p)};
    case FieldType::kUint16: return std::uint64_t{get_le<std::uint16_t>(p)};
    case FieldType::kInt32: return std::int64_t{get_le<std::int32_t>(p)};
    case FieldType::kUint32: return std::uint64_t{get_le<std::uint32_t>(p)};
    case FieldType::kInt64: return get_le<std::int64_t>(p);
    case FieldType::kUint64: return get_le<std::uint64_t>(p);
    case FieldType::kFloat: return double{get_le<float>(p)};
    case FieldType::kDouble: return get_le<double>(p);
  }
  return std::uint64_t{0};
}

void append_scalar(std::string& out, const FieldScalar& v) {
  char buf[40];
  if (const auto* i = std::get_if<std::int64_t>(&v)) {
    std::snprintf(buf, sizeof buf, "%lld", static_cast<long long>(*i));
  } else if (const auto* u = std::get_if<std::uint64_t>(&v)) {
    std::snprintf(buf, sizeof buf, "%llu", static_cast<unsigned long long>(*u));
  } else {
    std::snprintf(buf, sizeof buf, "%.9g", std::get<double>(v));
  }
  out += buf;
}

}  // namespace

const FieldValue* MessageView::find(std::string_view name) const {
  for (const FieldValue& f : fields) {
    if (f.def->name == name) return &f;
  }
  return nullptr;
}

MessageView view(const MessageDef& def, std::span<const std::uint8_t, kMaxPayloadBytes> payload) {
  MessageView out;
  out.def = &def;
  const MessageLayout& layout = layout_of(def);
  out.fields.reserve(def.fields.size());
  for (std::size_t i = 0; i < def.fields.size(); ++i) {
    const FieldDef& f = def.fields[i];
    FieldValue value;
    value.def = &f;
    const std::uint8_t* p = payload.data() + layout.offset[i];
    if (f.type == FieldType::kChar) {
      const std::size_t n = f.array_length == 0 ? 1 : f.array_length;
      for (std::size_t k = 0; k < n && p[k] != 0; ++k) value.text.push_back(static_cast<char>(p[k]));
    } else {
      const std::size_t n = f.array_length == 0 ? 1 : f.array_length;
      value.values.reserve(n);
      for (std::size_t k = 0; k < n; ++k) value.values.push_back(read_element(f.type, p + k * type_size(f.type)));
    }
    out.fields.push_back(std::move(value));
  }
  return out;
}

std::string to_string(const MessageView& message) {
  std::string out(message.def->name);
  out += " {";
  bool first = true;
  for (const FieldValue& f : message.fields) {
    if (!first) out += ", ";
    first = false;
    out += f.def->name;
    out += '=';
    if (f.def->type == FieldType::kChar) {
      out += '"';
      for (const char c : f.text) {
        if (c == '"' || c == '\\') out += '\\';
        out += (static_cast<unsigned char>(c) < 0x20) ? '?' : c;
      }
      out += '"';
    } else if (f.def->array_length != 0) {
      out += '[';
      for (std::size_t k = 0; k < f.values.size(); ++k) {
        if (k) out += ", ";
        append_scalar(out, f.values[k]);
      }
      out += ']';
    } else {
      append_scalar(out, f.values.front());
    }
  }
  out += '}';
  return out;
}

}  // namespace netpen::mavlink
