#include "netpen/dvl/protocol.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace netpen::dvl {

namespace {

using nlohmann::json;
using nlohmann::ordered_json;

// Why a line was rejected, and where: thrown inside ReportParser only, caught per line.
enum class Cause { kMissing, kWrongType, kNonFinite };
struct LineError {
  Cause cause;
  std::string what;
};

[[noreturn]] void reject(Cause cause, std::string what) { throw LineError{cause, std::move(what)}; }

const char* type_name(const json& j) { return j.type_name(); }

// The report versions before json_v3 carried no covariance and no time_of_validity/time_of_transmission
// (protocol document, version history: both were added in software 2.1.0, json_v3).
bool is_old_format(std::string_view format) { return format == "json_v1" || format == "json_v2"; }

// A field of a JSON object, with its path for the error message.
class Fields {
 public:
  Fields(const json& object, std::string path) : object_(object), path_(std::move(path)) {}

  const json* find(const char* key) const {
    const auto it = object_.find(key);
    return it == object_.end() ? nullptr : &*it;
  }
  const json& at(const char* key) const {
    const json* j = find(key);
    if (j == nullptr) reject(Cause::kMissing, path(key) + ": missing");
    return *j;
  }
  std::string path(const char* key) const { return path_.empty() ? std::string(key) : path_ + "." + key; }

  double number(const char* key) const { return number_value(at(key), path(key)); }
  bool boolean(const char* key) const {
    const json& j = at(key);
    if (!j.is_boolean()) reject(Cause::kWrongType, path(key) + ": expected true or false, got " + type_name(j));
    return j.get<bool>();
  }
  std::string string(const char* key) const {
    const json& j = at(key);
    if (!j.is_string()) reject(Cause::kWrongType, path(key) + ": expected a string, got " + type_name(j));
    return j.get<std::string>();
  }
  std::int64_t integer(const char* key, std::int64_t lo, std::int64_t hi) const {
    return integer_value(at(key), path(key), lo, hi);
  }

  // null stands for a non-finite number: nlohmann (and so netpen's encode) writes NaN and infinities as
  // null, and ReportParser turns the bare NaN / Infinity of other writers into null before parsing.
  static double number_value(const json& j, const std::string& where) {
    if (j.is_null()) reject(Cause::kNonFinite, where + ": not a finite number (null, NaN or Infinity)");
    if (!j.is_number()) reject(Cause::kWrongType, where + ": expected a number, got " + type_name(j));
    const double v = j.get<double>();
    if (!std::isfinite(v)) reject(Cause::kNonFinite, where + ": not a finite number");
    return v;
  }
  static std::int64_t integer_value(const json& j, const std::string& where, std::int64_t lo, std::int64_t hi) {
    if (j.is_number_unsigned()) {
      const std::uint64_t u = j.get<std::uint64_t>();
      if (u > static_cast<std::uint64_t>(hi)) reject(Cause::kNonFinite, where + ": " + std::to_string(u) + " is out of range");
      return static_cast<std::int64_t>(u);
    }
    if (j.is_number_integer()) {
      const std::int64_t v = j.get<std::int64_t>();
      if (v < lo || v > hi) reject(Cause::kNonFinite, where + ": " + std::to_string(v) + " is out of range");
      return v;
    }
    if (j.is_number_float()) {  // an integral value written as a float, e.g. 0.0
      const double v = j.get<double>();
      if (!std::isfinite(v)) reject(Cause::kNonFinite, where + ": not a finite number");
      if (v != std::floor(v)) reject(Cause::kWrongType, where + ": expected an integer, got " + std::to_string(v));
      if (v < static_cast<double>(lo) || v >= static_cast<double>(hi)) reject(Cause::kNonFinite, where + ": out of range");
      return static_cast<std::int64_t>(v);
    }
    if (j.is_null()) reject(Cause::kNonFinite, where + ": not a finite number (null, NaN or Infinity)");
    reject(Cause::kWrongType, where + ": expected an integer, got " + type_name(j));
  }

 private:
  const json& object_;
  std::string path_;
};

constexpr std::int64_t kIntMin = std::numeric_limits<int>::min();
constexpr std::int64_t kIntMax = std::numeric_limits<int>::max();
constexpr std::int64_t kInt64Max = std::numeric_limits<std::int64_t>::max();

Transducer parse_transducer(const json& j, const std::string& where) {
  if (!j.is_object()) reject(Cause::kWrongType, where + ": expected an object, got " + type_name(j));
  const Fields f(j, where);
  Transducer t;
  t.id = static_cast<int>(f.integer("id", kIntMin, kIntMax));
  t.velocity_m_s = f.number("velocity");
  t.distance_m = f.number("distance");
  t.rssi_dbm = f.number("rssi");
  t.nsd_dbm = f.number("nsd");
  t.beam_valid = f.boolean("beam_valid");
  return t;
}

VelocityReport parse_velocity(const Fields& f) {
  VelocityReport r;
  r.format = f.string("format");
  r.time_ms = f.number("time");
  r.v_D_m_s = Eigen::Vector3d(f.number("vx"), f.number("vy"), f.number("vz"));
  r.fom = f.number("fom");
  r.altitude_m = f.number("altitude");
  r.velocity_valid = f.boolean("velocity_valid");
  r.status = static_cast<int>(f.integer("status", kIntMin, kIntMax));
  const json& beams = f.at("transducers");
  if (!beams.is_array() || beams.size() != r.transducers.size()) {
    reject(Cause::kWrongType, std::string("transducers: expected a list of 4 beams, got ") +
                                  (beams.is_array() ? std::to_string(beams.size()) + " entries" : type_name(beams)));
  }
  for (std::size_t k = 0; k < r.transducers.size(); ++k) {
    r.transducers[k] = parse_transducer(beams[k], "transducers[" + std::to_string(k) + "]");
  }
  // Added in json_v3: required from then on, defaulted before (NaN covariance: unknown; time 0: not given).
  const bool old = is_old_format(r.format);
  const json* cov = f.find("covariance");
  if (cov == nullptr) {
    if (!old) reject(Cause::kMissing, "covariance: missing (required from json_v3 on)");
    r.covariance.setConstant(std::numeric_limits<double>::quiet_NaN());
  } else {
    if (!cov->is_array() || cov->size() != 3) reject(Cause::kWrongType, "covariance: expected a 3x3 list of lists");
    for (int i = 0; i < 3; ++i) {
      const json& row = (*cov)[static_cast<std::size_t>(i)];
      if (!row.is_array() || row.size() != 3) reject(Cause::kWrongType, "covariance: expected a 3x3 list of lists");
      for (int k = 0; k < 3; ++k) {
        r.covariance(i, k) = Fields::number_value(
            row[static_cast<std::size_t>(k)], "covariance[" + std::to_string(i) + "][" + std::to_string(k) + "]");
      }
    }
  }
  for (auto [key, out] : {std::pair{"time_of_validity", &r.time_of_validity_us},
                          std::pair{"time_of_transmission", &r.time_of_transmission_us}}) {
    if (f.find(key) == nullptr) {
      if (!old) reject(Cause::kMissing, std::string(key) + ": missing (required from json_v3 on)");
      *out = 0;
    } else {
      *out = f.integer(key, 0, kInt64Max);
    }
  }
  return r;
}

DeadReckoningReport parse_dead_reckoning(const Fields& f) {
  DeadReckoningReport r;
  r.format = f.string("format");
  r.ts_s = f.number("ts");
  r.p_m = Eigen::Vector3d(f.number("x"), f.number("y"), f.number("z"));
  r.std_m = f.number("std");
  r.rpy_deg = Eigen::Vector3d(f.number("roll"), f.number("pitch"), f.number("yaw"));
  r.status = static_cast<int>(f.integer("status", kIntMin, kIntMax));
  return r;
}

Response parse_response(const Fields& f) {
  Response r;
  r.format = f.string("format");
  r.response_to = f.string("response_to");
  r.success = f.boolean("success");
  r.error_message = f.string("error_message");
  if (const json* result = f.find("result")) r.result = *result;
  return r;
}

// Python's json module writes NaN, Infinity and -Infinity, which are not JSON. Outside strings, turn
// them into null so that the line parses and the field is rejected as non-finite, not as garbage.
// Returns false when there was nothing to replace.
bool replace_non_finite_literals(std::string& text) {
  bool in_string = false;
  bool changed = false;
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size();) {
    const char c = text[i];
    if (in_string) {
      out += c;
      if (c == '\\' && i + 1 < text.size()) {
        out += text[i + 1];
        i += 2;
        continue;
      }
      if (c == '"') in_string = false;
      ++i;
      continue;
    }
    if (c == '"') {
      in_string = true;
      out += c;
      ++i;
      continue;
    }
    bool replaced = false;
    for (const std::string_view word : {std::string_view("-Infinity"), std::string_view("Infinity"), std::string_view("NaN")}) {
      if (text.compare(i, word.size(), word) == 0) {
        out += "null";
        i += word.size();
        replaced = changed = true;
        break;
      }
    }
    if (!replaced) {
      out += c;
      ++i;
    }
  }
  if (changed) text = std::move(out);
  return changed;
}

bool is_blank(std::string_view s) {
  return std::all_of(s.begin(), s.end(), [](char c) { return c == ' ' || c == '\t' || c == '\r'; });
}

}  // namespace

std::string to_string(const ParserStats& s) {
  const auto u = [](std::uint64_t v) { return std::to_string(v); };
  return "lines " + u(s.lines) + ", velocity " + u(s.velocity) + ", dead_reckoning " + u(s.dead_reckoning) +
         ", responses " + u(s.responses) + ", malformed_json " + u(s.malformed_json) + ", missing_fields " +
         u(s.missing_fields) + ", wrong_type " + u(s.wrong_type) + ", non_finite " + u(s.non_finite) +
         ", unknown_type " + u(s.unknown_type) + ", overlong_lines " + u(s.overlong_lines) + ", dropped_partial " +
         u(s.dropped_partial);
}

ReportParser::ReportParser(std::size_t max_line_bytes) : max_line_bytes_(std::max<std::size_t>(max_line_bytes, 1)) {}

std::vector<Report> ReportParser::feed(std::string_view text) {
  return feed(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
}

std::vector<Report> ReportParser::feed(std::span<const std::uint8_t> bytes) {
  std::vector<Report> out;
  const char* p = reinterpret_cast<const char*>(bytes.data());
  const char* const end = p + bytes.size();
  while (p < end) {
    const char* newline = std::find(p, end, '\n');
    if (!discarding_) {
      const std::size_t room = max_line_bytes_ - line_.size();
      const std::size_t take = static_cast<std::size_t>(newline - p);
      if (take > room) {  // the line outgrows the buffer: count it once, drop it up to its newline
        ++stats_.lines;
        ++stats_.overlong_lines;
        last_error_ = "line longer than " + std::to_string(max_line_bytes_) + " bytes: dropped";
        line_.clear();
        discarding_ = true;
      } else {
        line_.append(p, take);
      }
    }
    if (newline == end) break;
    if (discarding_) {
      discarding_ = false;
    } else {
      finish_line(out);
    }
    p = newline + 1;
  }
  return out;
}

void ReportParser::reset() {
  stats_.dropped_partial += line_.size();
  line_.clear();
  discarding_ = false;
}

void ReportParser::finish_line(std::vector<Report>& out) {
  std::string text;
  text.swap(line_);
  if (!text.empty() && text.back() == '\r') text.pop_back();
  if (is_blank(text)) return;
  ++stats_.lines;
  json j = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() && replace_non_finite_literals(text)) j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    ++stats_.malformed_json;
    last_error_ = j.is_discarded() ? "not JSON" : std::string("not a JSON object but ") + j.type_name();
    return;
  }
  try {
    const Fields f(j, "");
    const std::string type = f.string("type");
    if (type == "velocity") {
      out.emplace_back(parse_velocity(f));
      ++stats_.velocity;
    } else if (type == "position_local") {
      out.emplace_back(parse_dead_reckoning(f));
      ++stats_.dead_reckoning;
    } else if (type == "response") {
      out.emplace_back(parse_response(f));
      ++stats_.responses;
    } else {
      ++stats_.unknown_type;
      last_error_ = "type: unknown report type '" + type + "'";
    }
  } catch (const LineError& e) {
    switch (e.cause) {
      case Cause::kMissing: ++stats_.missing_fields; break;
      case Cause::kWrongType: ++stats_.wrong_type; break;
      case Cause::kNonFinite: ++stats_.non_finite; break;
    }
    last_error_ = e.what;
  }
}

std::string encode(const VelocityReport& r) {
  const bool old = is_old_format(r.format);
  ordered_json j;
  j["time"] = r.time_ms;
  j["vx"] = r.v_D_m_s.x();
  j["vy"] = r.v_D_m_s.y();
  j["vz"] = r.v_D_m_s.z();
  j["fom"] = r.fom;
  if (!old) {
    ordered_json cov = ordered_json::array();
    for (int i = 0; i < 3; ++i) cov.push_back({r.covariance(i, 0), r.covariance(i, 1), r.covariance(i, 2)});
    j["covariance"] = std::move(cov);
  }
  j["altitude"] = r.altitude_m;
  ordered_json beams = ordered_json::array();
  for (const Transducer& t : r.transducers) {
    ordered_json b;
    b["id"] = t.id;
    b["velocity"] = t.velocity_m_s;
    b["distance"] = t.distance_m;
    b["rssi"] = t.rssi_dbm;
    b["nsd"] = t.nsd_dbm;
    b["beam_valid"] = t.beam_valid;
    beams.push_back(std::move(b));
  }
  j["transducers"] = std::move(beams);
  j["velocity_valid"] = r.velocity_valid;
  j["status"] = r.status;
  j["format"] = r.format;
  j["type"] = "velocity";
  if (!old) {
    j["time_of_validity"] = r.time_of_validity_us;
    j["time_of_transmission"] = r.time_of_transmission_us;
  }
  return j.dump() + '\n';
}

std::string encode(const DeadReckoningReport& r) {
  ordered_json j;
  j["ts"] = r.ts_s;
  j["x"] = r.p_m.x();
  j["y"] = r.p_m.y();
  j["z"] = r.p_m.z();
  j["std"] = r.std_m;
  j["roll"] = r.rpy_deg.x();
  j["pitch"] = r.rpy_deg.y();
  j["yaw"] = r.rpy_deg.z();
  j["type"] = "position_local";
  j["status"] = r.status;
  j["format"] = r.format;
  return j.dump() + '\n';
}

std::string encode(const Response& r) {
  ordered_json j;
  j["response_to"] = r.response_to;
  j["success"] = r.success;
  j["error_message"] = r.error_message;
  j["result"] = r.result;
  j["format"] = r.format;
  j["type"] = "response";
  return j.dump() + '\n';
}

std::string command_line(std::string_view command, const nlohmann::json& parameters) {
  ordered_json j;
  j["command"] = std::string(command);
  if (!parameters.is_null()) j["parameters"] = parameters;
  return j.dump() + '\n';
}

std::optional<Command> parse_command(std::string_view line) {
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.remove_suffix(1);
  const json j = json::parse(line, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) return std::nullopt;
  const auto command = j.find("command");
  if (command == j.end() || !command->is_string()) return std::nullopt;
  Command out;
  out.command = command->get<std::string>();
  if (const auto p = j.find("parameters"); p != j.end()) {
    if (!p->is_object()) return std::nullopt;
    out.parameters = *p;
  }
  return out;
}

DvlSample to_dvl_sample(const VelocityReport& report, Time stamp) {
  DvlSample s;
  s.stamp = stamp;
  s.valid = report.velocity_valid && report.v_D_m_s.allFinite();
  if (s.valid) s.velocity_m_s = report.v_D_m_s;
  return s;
}

Time validity_stamp(const VelocityReport& report, Time arrival, double max_delay_s) {
  if (report.time_of_validity_us <= 0 || report.time_of_transmission_us <= 0) return arrival;
  const std::int64_t delay_us = report.time_of_transmission_us - report.time_of_validity_us;
  if (delay_us < 0 || !(static_cast<double>(delay_us) <= max_delay_s * 1e6)) return arrival;
  return arrival - delay_us * 1000;
}

}  // namespace netpen::dvl
