#pragma once
// The Water Linked DVL A50 / A125 JSON protocol ("Ethernet protocol (TCP)", format json_v3.1): the DVL is
// a TCP server on port 16171 and writes one JSON object per line. docs/dvl.md gives every field, where
// each fact comes from, and what netpen does with old format versions.
//
//  - velocity reports ("type": "velocity"), one per velocity calculation, 2-15 Hz;
//  - dead-reckoning reports ("type": "position_local"), 5 Hz;
//  - responses to commands ("type": "response").
// Commands go the other way as single JSON lines: {"command": "reset_dead_reckoning"}, calibrate_gyro,
// trigger_ping, get_config, {"command": "set_config", "parameters": {...}}.
//
// The velocities are in the DVL's own frame D (x forward = LED side, y right, z down = towards the
// transducers), or in its "vehicle frame" when a mounting rotation offset is configured in the DVL. netpen
// leaves the DVL's offset at 0 and puts the mount into the installation file (X_BD): the EKF rotates the
// velocity into the body through it. Nothing here converts frames.
//
// This is wire format only: no I/O, no clock. The TCP side is client.hpp.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "netpen/core/msgs.hpp"
#include "netpen/core/time.hpp"

namespace netpen::dvl {

// One of the four beams of a velocity report.
struct Transducer {
  int id = 0;                  // 0..3
  double velocity_m_s = 0.0;   // along the beam
  double distance_m = 0.0;     // along the beam to the reflecting surface; -1 when nothing was decoded
  double rssi_dbm = 0.0;       // received signal strength
  double nsd_dbm = 0.0;        // noise spectral density
  bool beam_valid = false;
};

// "type": "velocity". Field names in the JSON: time, vx, vy, vz, fom, covariance, altitude, transducers,
// velocity_valid, status, format, type, time_of_validity, time_of_transmission.
struct VelocityReport {
  double time_ms = 0.0;                                 // time since the previous velocity report
  Eigen::Vector3d v_D_m_s = Eigen::Vector3d::Zero();    // vx, vy, vz in the DVL frame
  double fom = 0.0;                                     // figure of merit (m/s)
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero(); // (m/s)^2; all NaN when the report has none (json_v1/v2)
  double altitude_m = 0.0;                              // along z_D to the reflecting surface
  bool velocity_valid = false;                          // the DVL has a lock on the reflecting surface
  int status = 0;                                       // bit 0: high temperature, thermal shutdown soon
  std::int64_t time_of_validity_us = 0;      // Unix µs, centre of the ping; 0 when the report has none
  std::int64_t time_of_transmission_us = 0;  // Unix µs, just before sending; 0 when the report has none
  std::array<Transducer, 4> transducers{};
  std::string format = "json_v3.1";
};

// "type": "position_local": the DVL's own dead reckoning, in the frame its axes had at the last reset.
struct DeadReckoningReport {
  double ts_s = 0.0;                              // Unix time of the report, seconds
  Eigen::Vector3d p_m = Eigen::Vector3d::Zero();  // x, y, z (z down)
  double std_m = 0.0;                             // standard deviation (figure of merit) of the position
  Eigen::Vector3d rpy_deg = Eigen::Vector3d::Zero();  // roll, pitch, yaw (degrees)
  int status = 0;                                 // 0: no errors, 1 otherwise
  std::string format = "json_v3.1";
};

// "type": "response": the answer to a command.
struct Response {
  std::string response_to;  // the command answered, e.g. "get_config"
  bool success = false;
  std::string error_message;  // non-empty when success is false
  nlohmann::json result;      // null, or get_config's parameters
  std::string format = "json_v3.1";
};

using Report = std::variant<VelocityReport, DeadReckoningReport, Response>;

// Every complete non-blank line lands in exactly one of: velocity, dead_reckoning, responses (accepted)
// or malformed_json, missing_fields, wrong_type, non_finite, unknown_type, overlong_lines (rejected), so
// lines == velocity + dead_reckoning + responses + rejected(). The first failed check names the cause.
struct ParserStats {
  std::uint64_t lines = 0;           // complete non-blank lines, accepted or not
  std::uint64_t velocity = 0;
  std::uint64_t dead_reckoning = 0;
  std::uint64_t responses = 0;
  std::uint64_t malformed_json = 0;  // not JSON (truncated, garbage, a bare NaN), or not a JSON object
  std::uint64_t missing_fields = 0;  // a required field is absent
  std::uint64_t non_finite = 0;      // a number that is not finite (1e999) or an integer out of range
  std::uint64_t unknown_type = 0;    // "type" is none of velocity, position_local, response
  std::uint64_t overlong_lines = 0;  // longer than the parser's line limit: dropped up to the next newline
  std::uint64_t wrong_type = 0;      // a field of the wrong JSON type (a string for a number, 3 transducers)
  std::uint64_t dropped_partial = 0; // bytes of an unfinished line thrown away by reset() (a reconnect)
  std::uint64_t rejected() const {
    return malformed_json + missing_fields + non_finite + unknown_type + overlong_lines + wrong_type;
  }
};

// "lines 12, velocity 10, ..., wrong_type 0": every counter, for logs and summaries.
std::string to_string(const ParserStats& stats);

// Newline-framed JSON reports in, reports out. Never throws on wire input: a bad line is counted by cause
// (ParserStats) and skipped, and the parser goes on with the next line. Holds at most max_line_bytes of an
// unfinished line; a longer line is dropped whole (counted once) up to its newline. A trailing '\r' is
// removed; blank lines are ignored.
class ReportParser {
 public:
  // A velocity report of the A50 is about 1.2 kB on one line; the default leaves ample room.
  static constexpr std::size_t kDefaultMaxLineBytes = 16 * 1024;
  explicit ReportParser(std::size_t max_line_bytes = kDefaultMaxLineBytes);

  std::vector<Report> feed(std::span<const std::uint8_t> bytes);
  std::vector<Report> feed(std::string_view text);
  // Throws away an unfinished line (counted in dropped_partial): call it when the stream restarts, so
  // that the tail of one connection is never glued to the head of the next.
  void reset();

  const ParserStats& stats() const { return stats_; }
  // Why the last rejected line was rejected: "transducers[2].rssi: expected a number, got string".
  const std::string& last_error() const { return last_error_; }
  std::size_t pending_bytes() const { return line_.size(); }

 private:
  void finish_line(std::vector<Report>& out);

  std::size_t max_line_bytes_;
  std::string line_;
  bool discarding_ = false;  // inside an overlong line, until its newline
  ParserStats stats_;
  std::string last_error_;
};

// One line each, ending in '\n', with every field the DVL writes, in the DVL's order (the examples of the
// protocol document). Doubles are written so that they parse back to the same value; a non-finite double
// is written as null (nlohmann's rule), which ReportParser rejects as non-finite. A VelocityReport whose
// format is "json_v1" or "json_v2" is written as those versions were: without covariance,
// time_of_validity and time_of_transmission.
std::string encode(const VelocityReport& report);
std::string encode(const DeadReckoningReport& report);
std::string encode(const Response& response);

// {"command":"reset_dead_reckoning"} or, with parameters (not null), {"command":"set_config",
// "parameters":{...}}; one line ending in '\n'.
std::string command_line(std::string_view command, const nlohmann::json& parameters = {});

// A command line as the DVL reads it (the simulated A50's side): {"command": NAME[, "parameters": {...}]}.
// nullopt for anything else (not JSON, no string "command", parameters not an object).
struct Command {
  std::string command;
  nlohmann::json parameters;  // null when absent
};
std::optional<Command> parse_command(std::string_view line);

// The velocity report as a netpen DvlSample with the given stamp: valid only when velocity_valid and the
// velocity is finite; an invalid sample carries a zero velocity. The velocity stays in the DVL frame D.
DvlSample to_dvl_sample(const VelocityReport& report, Time stamp);

// The instant the velocity was valid, on the receiver's clock: arrival minus the DVL's own processing
// delay (time_of_transmission - time_of_validity). Network latency is not in it. Falls back to `arrival`
// when the report has no such times (json_v1/v2) or the delay is negative or above max_delay_s.
Time validity_stamp(const VelocityReport& report, Time arrival, double max_delay_s = 1.0);

}  // namespace netpen::dvl
