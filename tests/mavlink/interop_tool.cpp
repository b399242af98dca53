// mavlink_interop_tool: netpen's half of the check against node-mavlink (tests/interop/mavlink_check.mjs).
//   mavlink_interop_tool write FRAMES.bin EXPECTED.json   netpen packs every message it implements
//   mavlink_interop_tool check FRAMES.bin EXPECTED.json   netpen parses frames node-mavlink packed
// The JSON lists each frame's header and field values: integers of 64 bits as decimal strings (JSON
// numbers lose them past 2^53), floats as the exact value of the float, char arrays as strings.
// Exit 0 when everything matched, 1 on any difference (each one printed), 2 on usage errors.
#include <cstdio>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "netpen/mavlink/codec.hpp"
#include "netpen/mavlink/parser.hpp"
#include "sample_values.hpp"

namespace nm = netpen::mavlink;
using nlohmann::json;

namespace {

template <class Element>
json element_json(const Element& v) {
  if constexpr (std::is_same_v<Element, std::int64_t> || std::is_same_v<Element, std::uint64_t>) {
    return std::to_string(v);
  } else if constexpr (std::is_floating_point_v<Element>) {
    return static_cast<double>(v);
  } else {
    return static_cast<std::int64_t>(v);
  }
}

template <class Msg>
json fields_json(const Msg& msg) {
  json out = json::object();
  Msg::for_each_field(msg, [&](std::string_view name, const auto& member) {
    using M = std::remove_cvref_t<decltype(member)>;
    if constexpr (nm::detail::ArrayTraits<M>::kIsArray) {
      using E = typename nm::detail::ArrayTraits<M>::Element;
      if constexpr (std::is_same_v<E, char>) {
        out[std::string(name)] = std::string(nm::text_of(member));
      } else {
        json a = json::array();
        for (const auto& e : member) a.push_back(element_json(e));
        out[std::string(name)] = a;
      }
    } else {
      out[std::string(name)] = element_json(member);
    }
  });
  return out;
}

struct Writer {
  std::vector<std::uint8_t> bytes;
  json frames = json::array();
  std::uint8_t seq = 0;

  template <class Msg>
  void add(const Msg& msg, const std::string& note) {
    const nm::FrameHeader header{seq++, 1, 1};
    const nm::EncodedFrame f = nm::encode(header, msg);
    bytes.insert(bytes.end(), f.view().begin(), f.view().end());
    frames.push_back({{"name", std::string(nm::find_message(Msg::kId)->name)},
                      {"msgid", Msg::kId},
                      {"seq", header.seq},
                      {"sysid", header.sysid},
                      {"compid", header.compid},
                      {"payload_length", f.bytes[1]},
                      {"note", note},
                      {"fields", fields_json(msg)}});
  }
};

int write(const std::string& bin_path, const std::string& json_path) {
  Writer w;
  nm::for_each_message_type([&]<class Msg>() { w.add(nm::testing::sample_message<Msg>(0), "every field set"); });
  // Trailing zeros truncated: MANUAL_CONTROL without extensions (11 of 30 bytes), and with only the
  // first extensions set; COMMAND_ACK without its extensions; a short STATUSTEXT, whose text ends in zeros.
  nm::ManualControl manual;
  manual.target = 1;
  manual.x = -250;
  manual.y = 120;
  manual.z = 500;
  manual.r = -1000;
  manual.buttons = 0x0101;
  w.add(manual, "extensions zero: truncated");
  manual.buttons2 = 0x8000;
  manual.enabled_extensions = 0x01;
  manual.s = -700;
  w.add(manual, "first extensions only");
  nm::CommandAck ack;
  ack.command = 400;  // MAV_CMD_COMPONENT_ARM_DISARM
  ack.result = 4;     // MAV_RESULT_FAILED
  w.add(ack, "extensions zero: truncated");
  nm::StatusText text;
  text.severity = 6;
  nm::set_text(text.text, "Armed");
  w.add(text, "short text: truncated");
  nm::RcChannelsOverride rc;
  rc.target_system = 1;
  rc.target_component = 1;
  rc.chan3_raw = 1500;
  rc.chan18_raw = 1900;  // the last extension
  w.add(rc, "last extension set");

  std::ofstream(bin_path, std::ios::binary).write(reinterpret_cast<const char*>(w.bytes.data()),
                                                  static_cast<std::streamsize>(w.bytes.size()));
  std::ofstream(json_path) << json{{"producer", "netpen"}, {"frames", w.frames}}.dump(1) << "\n";
  std::printf("netpen wrote %zu frames (%zu messages, %zu bytes) to %s\n", w.frames.size(), nm::kMessageCount,
              w.bytes.size(), bin_path.c_str());
  return 0;
}

// One expected JSON value against one decoded element.
bool same_scalar(const json& want, const nm::FieldScalar& got, nm::FieldType type) {
  if (type == nm::FieldType::kFloat || type == nm::FieldType::kDouble) {
    return want.is_number() && want.get<double>() == std::get<double>(got);
  }
  if (const auto* u = std::get_if<std::uint64_t>(&got)) {
    return want.is_string() ? want.get<std::string>() == std::to_string(*u)
                            : want.is_number_integer() && want.get<std::int64_t>() >= 0 && want.get<std::uint64_t>() == *u;
  }
  const std::int64_t i = std::get<std::int64_t>(got);
  return want.is_string() ? want.get<std::string>() == std::to_string(i) : want.is_number_integer() && want.get<std::int64_t>() == i;
}

int check(const std::string& bin_path, const std::string& json_path) {
  std::ifstream bin_file(bin_path, std::ios::binary);
  std::ifstream json_file(json_path);
  if (!bin_file || !json_file) {
    std::fprintf(stderr, "mavlink_interop_tool: cannot read %s or %s\n", bin_path.c_str(), json_path.c_str());
    return 2;
  }
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(bin_file)), std::istreambuf_iterator<char>());
  const json expected = json::parse(json_file);
  nm::Parser parser;
  std::vector<nm::Frame> frames;
  parser.push(bytes, [&](const nm::Frame& f) { frames.push_back(f); });
  parser.finish([&](const nm::Frame& f) { frames.push_back(f); });

  int errors = 0;
  const auto fail = [&](const std::string& what) {
    std::fprintf(stderr, "MISMATCH %s\n", what.c_str());
    ++errors;
  };
  const json& want_frames = expected.at("frames");
  if (frames.size() != want_frames.size()) {
    fail("frame count: netpen parsed " + std::to_string(frames.size()) + ", " + expected.value("producer", "?") +
         " wrote " + std::to_string(want_frames.size()) + "; " + nm::to_string(parser.stats()));
  }
  std::size_t fields = 0, v1 = 0, truncated = 0, extension_frames = 0;
  std::vector<std::string> names;
  for (std::size_t k = 0; k < std::min(frames.size(), want_frames.size()); ++k) {
    const nm::Frame& f = frames[k];
    const json& w = want_frames[k];
    const std::string where = "frame " + std::to_string(k) + " (" + w.value("name", "?") + ")";
    if (f.msgid != w.at("msgid").get<std::uint32_t>()) fail(where + ": msgid " + std::to_string(f.msgid));
    if (f.seq != w.at("seq").get<int>() || f.sysid != w.at("sysid").get<int>() || f.compid != w.at("compid").get<int>()) {
      fail(where + ": header seq/sysid/compid");
    }
    if (f.version != w.value("version", 2)) fail(where + ": version " + std::to_string(f.version));
    if (f.payload_length != w.at("payload_length").get<std::size_t>()) {
      fail(where + ": payload length " + std::to_string(f.payload_length) + ", expected " + w.at("payload_length").dump());
    }
    if (f.version == 1) ++v1;
    if (f.payload_length < nm::layout_of(*f.def).max_length) ++truncated;
    if (f.payload_length > nm::layout_of(*f.def).base_length) ++extension_frames;
    if (std::find(names.begin(), names.end(), std::string(f.def->name)) == names.end()) names.emplace_back(f.def->name);
    const nm::MessageView view = nm::view(f);
    const json& want_fields = w.at("fields");
    if (want_fields.size() != view.fields.size()) {
      fail(where + ": " + std::to_string(want_fields.size()) + " fields expected, netpen has " + std::to_string(view.fields.size()));
    }
    for (const nm::FieldValue& v : view.fields) {
      const std::string name(v.def->name);
      if (!want_fields.contains(name)) {
        fail(where + ": no expected value for " + name);
        continue;
      }
      const json& want = want_fields.at(name);
      bool same = true;
      if (v.def->type == nm::FieldType::kChar) {
        same = want.is_string() && want.get<std::string>() == v.text;
      } else if (v.def->array_length != 0) {
        same = want.is_array() && want.size() == v.values.size();
        for (std::size_t e = 0; same && e < v.values.size(); ++e) same = same_scalar(want[e], v.values[e], v.def->type);
      } else {
        same = same_scalar(want, v.values[0], v.def->type);
      }
      if (!same) fail(where + ": " + name + " = " + nm::to_string(view) + ", expected " + want.dump());
      ++fields;
    }
  }
  const std::uint64_t want_signed = expected.value("signed_frames", 0);
  if (parser.stats().signed_unsupported != want_signed) {
    fail("signed frames rejected: " + std::to_string(parser.stats().signed_unsupported) + ", expected " +
         std::to_string(want_signed));
  }
  if (parser.stats().bad_crc + parser.stats().unknown_msgid + parser.stats().bad_length + parser.stats().truncated != 0) {
    fail("parser rejections: " + nm::to_string(parser.stats()));
  }
  std::printf("%s -> netpen: %zu frames of %zu messages parsed, %zu fields compared (%zu MAVLink 1, %zu truncated, "
              "%zu with extension bytes), %llu signed frame(s) rejected as unsupported: %s\n",
              expected.value("producer", "?").c_str(), frames.size(), names.size(), fields, v1, truncated,
              extension_frames, static_cast<unsigned long long>(parser.stats().signed_unsupported),
              errors == 0 ? "all equal" : "MISMATCHES");
  std::printf("netpen parser: %s\n", nm::to_string(parser.stats()).c_str());
  return errors == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4 || (std::string(argv[1]) != "write" && std::string(argv[1]) != "check")) {
    std::fprintf(stderr, "usage: %s write|check FRAMES.bin EXPECTED.json\n", argv[0]);
    return 2;
  }
  try {
    return std::string(argv[1]) == "write" ? write(argv[2], argv[3]) : check(argv[2], argv[3]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mavlink_interop_tool: %s\n", e.what());
    return 1;
  }
}
