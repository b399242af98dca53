// The Water Linked DVL JSON protocol: the documentation's own example reports (waterlinked_examples.hpp),
// every malformed case, and encode -> parse round trips.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "netpen/dvl/protocol.hpp"
#include "waterlinked_examples.hpp"

namespace netpen::dvl {
namespace {

using nlohmann::json;
using nlohmann::ordered_json;

// The document's examples are indented over many lines; the DVL sends each on one line.
std::string one_line(std::string_view text) {
  std::string out;
  for (const char c : text) out += (c == '\n' || c == '\r') ? ' ' : c;
  return out + '\n';
}

// The value of a number as printed in the document (strtod: the nearest double), independent of nlohmann.
double printed(const char* text) { return std::strtod(text, nullptr); }

template <class T>
T only(const std::vector<Report>& reports) {
  EXPECT_EQ(reports.size(), 1u);
  if (reports.size() != 1 || !std::holds_alternative<T>(reports[0])) {
    ADD_FAILURE() << "expected exactly one report of the asked type";
    return T{};
  }
  return std::get<T>(reports[0]);
}

std::uint64_t accepted(const ParserStats& s) { return s.velocity + s.dead_reckoning + s.responses; }

TEST(DvlProtocol, ParsesTheDocumentedVelocityReport) {
  ReportParser p;
  const VelocityReport r = only<VelocityReport>(p.feed(one_line(testdata::kVelocityV31)));
  EXPECT_EQ(r.time_ms, printed("106.3935775756836"));
  EXPECT_EQ(r.v_D_m_s.x(), printed("-3.713480691658333e-05"));
  EXPECT_EQ(r.v_D_m_s.y(), printed("5.703703573090024e-05"));
  EXPECT_EQ(r.v_D_m_s.z(), printed("2.4990416932269e-05"));
  EXPECT_EQ(r.fom, printed("0.00016016385052353144"));
  EXPECT_EQ(r.covariance(0, 0), printed("2.4471841442164077e-08"));
  EXPECT_EQ(r.covariance(0, 1), printed("-3.3937477272871774e-09"));
  EXPECT_EQ(r.covariance(1, 2), printed("4.0409570134514183e-10"));
  EXPECT_EQ(r.covariance(2, 0), printed("-1.6659699175747278e-09"));
  EXPECT_EQ(r.covariance(2, 2), printed("1.5971971523143225e-09"));
  EXPECT_EQ(r.covariance, r.covariance.transpose());  // as printed: symmetric
  EXPECT_EQ(r.altitude_m, printed("0.4949815273284912"));
  EXPECT_TRUE(r.velocity_valid);
  EXPECT_EQ(r.status, 0);
  EXPECT_EQ(r.format, "json_v3.1");
  EXPECT_EQ(r.time_of_validity_us, 1638191471563017);
  EXPECT_EQ(r.time_of_transmission_us, 1638191471752336);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(r.transducers[static_cast<std::size_t>(k)].id, k);
    EXPECT_TRUE(r.transducers[static_cast<std::size_t>(k)].beam_valid);
  }
  EXPECT_EQ(r.transducers[2].velocity_m_s, printed("2.7863150535267778e-05"));
  EXPECT_EQ(r.transducers[2].distance_m, printed("0.537600040435791"));
  EXPECT_EQ(r.transducers[2].rssi_dbm, printed("-27.180519104003906"));
  EXPECT_EQ(r.transducers[3].nsd_dbm, printed("-88.32147216796875"));
  EXPECT_EQ(p.stats().lines, 1u);
  EXPECT_EQ(p.stats().velocity, 1u);
  EXPECT_EQ(p.stats().rejected(), 0u);
}

TEST(DvlProtocol, ParsesTheDocumentedDeadReckoningReport) {
  ReportParser p;
  const DeadReckoningReport r = only<DeadReckoningReport>(p.feed(one_line(testdata::kDeadReckoningV31)));
  EXPECT_EQ(r.ts_s, 49056.809);
  EXPECT_EQ(r.p_m.x(), printed("12.43563613697886467"));  // more digits than a double holds: the nearest one
  EXPECT_EQ(r.p_m.y(), printed("64.617631152402609587"));
  EXPECT_EQ(r.p_m.z(), printed("1.767641898933798075"));
  EXPECT_EQ(r.std_m, printed("0.001959984190762043"));
  EXPECT_EQ(r.rpy_deg, Eigen::Vector3d::Constant(printed("0.6173566579818726")));
  EXPECT_EQ(r.status, 0);
  EXPECT_EQ(r.format, "json_v3.1");
  EXPECT_EQ(p.stats().dead_reckoning, 1u);
}

TEST(DvlProtocol, ParsesTheDocumentedResponses) {
  ReportParser p;
  for (const auto& [text, command] : {std::pair{testdata::kResponseResetDeadReckoning, "reset_dead_reckoning"},
                                      std::pair{testdata::kResponseCalibrateGyro, "calibrate_gyro"},
                                      std::pair{testdata::kResponseTriggerPing, "trigger_ping"},
                                      std::pair{testdata::kResponseSetConfig, "set_config"}}) {
    const Response r = only<Response>(p.feed(one_line(text)));
    EXPECT_EQ(r.response_to, command);
    EXPECT_TRUE(r.success);
    EXPECT_EQ(r.error_message, "");
    EXPECT_TRUE(r.result.is_null());
    EXPECT_EQ(r.format, "json_v3.1");
  }
  const Response config = only<Response>(p.feed(one_line(testdata::kResponseGetConfig)));
  EXPECT_EQ(config.response_to, "get_config");
  EXPECT_EQ(config.result.at("speed_of_sound").get<double>(), 1475.0);
  EXPECT_EQ(config.result.at("mounting_rotation_offset").get<double>(), 20.0);
  EXPECT_EQ(config.result.at("range_mode").get<std::string>(), "auto");
  EXPECT_TRUE(config.result.at("acoustic_enabled").get<bool>());
  EXPECT_FALSE(config.result.at("dark_mode_enabled").get<bool>());
  EXPECT_EQ(p.stats().responses, 5u);
  EXPECT_EQ(p.stats().rejected(), 0u);
}

TEST(DvlProtocol, OldFormatsGetTheDocumentedDefaults) {
  ReportParser p;
  const VelocityReport v = only<VelocityReport>(p.feed(one_line(testdata::kVelocityV1)));
  EXPECT_EQ(v.format, "json_v1");
  EXPECT_EQ(v.v_D_m_s.x(), printed("-0.00563613697886467"));
  EXPECT_EQ(v.transducers[1].rssi_dbm, printed("35.403541564941406"));
  EXPECT_TRUE(v.covariance.array().isNaN().all());  // no covariance before json_v3: unknown
  EXPECT_EQ(v.time_of_validity_us, 0);              // and no times: "not given"
  EXPECT_EQ(v.time_of_transmission_us, 0);
  const DeadReckoningReport d = only<DeadReckoningReport>(p.feed(one_line(testdata::kDeadReckoningV2)));
  EXPECT_EQ(d.format, "json_v2");
  EXPECT_EQ(d.p_m.y(), printed("64.617631152402609587"));
  // The same fields are required from json_v3 on.
  json j = json::parse(testdata::kVelocityV31);
  for (const char* key : {"covariance", "time_of_validity", "time_of_transmission"}) {
    json cut = j;
    cut.erase(key);
    EXPECT_TRUE(p.feed(cut.dump() + "\n").empty()) << key;
    cut["format"] = "json_v2";
    EXPECT_EQ(p.feed(cut.dump() + "\n").size(), 1u) << key;
  }
  EXPECT_EQ(p.stats().missing_fields, 3u);
}

// Removing any required field rejects the line as missing_fields; the next good line still parses.
TEST(DvlProtocol, EveryRequiredFieldIsRequired) {
  struct Case {
    const char* text;
    std::vector<std::string> optional;
  };
  for (const Case& c : {Case{testdata::kVelocityV31, {}}, Case{testdata::kDeadReckoningV31, {}},
                        Case{testdata::kResponseGetConfig, {"result"}}}) {
    const json full = json::parse(c.text);
    for (const auto& [key, value] : full.items()) {
      ReportParser p;
      json cut = full;
      cut.erase(key);
      const bool optional = std::find(c.optional.begin(), c.optional.end(), key) != c.optional.end();
      EXPECT_EQ(p.feed(cut.dump() + "\n").size(), optional ? 1u : 0u) << key;
      EXPECT_EQ(p.stats().missing_fields, optional ? 0u : 1u) << key;
      EXPECT_EQ(p.feed(full.dump() + "\n").size(), 1u);
    }
  }
  // And every field of every transducer.
  const json full = json::parse(testdata::kVelocityV31);
  for (std::size_t k = 0; k < 4; ++k) {
    for (const auto& [key, value] : full["transducers"][k].items()) {
      ReportParser p;
      json cut = full;
      cut["transducers"][k].erase(key);
      EXPECT_TRUE(p.feed(cut.dump() + "\n").empty()) << k << " " << key;
      EXPECT_EQ(p.stats().missing_fields, 1u) << k << " " << key;
      EXPECT_NE(p.last_error().find("transducers[" + std::to_string(k) + "]." + key), std::string::npos) << p.last_error();
    }
  }
}

// A string where a number (or bool, or string) belongs is wrong_type; null where a number belongs is
// non_finite (nlohmann writes NaN as null), for every field.
TEST(DvlProtocol, EveryFieldIsTypeChecked) {
  for (const char* text : {testdata::kVelocityV31, testdata::kDeadReckoningV31, testdata::kResponseSetConfig}) {
    const json full = json::parse(text);
    for (const auto& [key, value] : full.items()) {
      if (key == "result") continue;  // any JSON value
      ReportParser p;
      json bad = full;
      bad[key] = value.is_string() ? json(42) : json("0.1");
      EXPECT_TRUE(p.feed(bad.dump() + "\n").empty()) << key;
      if (key == "type") {
        EXPECT_EQ(p.stats().wrong_type, 1u) << key;
        continue;
      }
      EXPECT_EQ(p.stats().wrong_type, 1u) << key << ": " << p.last_error();
      if (value.is_number()) {
        bad[key] = nullptr;
        EXPECT_TRUE(p.feed(bad.dump() + "\n").empty()) << key;
        EXPECT_EQ(p.stats().non_finite, 1u) << key;
      }
    }
  }
}

TEST(DvlProtocol, NonFiniteNumbersAreRejectedAsSuch) {
  const std::string good = json::parse(testdata::kVelocityV31).dump();
  const auto with = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    const std::size_t at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return s.replace(at, from.size(), to) + "\n";
  };
  ReportParser p;
  // Python's json module writes these; they are not JSON.
  EXPECT_TRUE(p.feed(with("\"vx\":-3.713480691658333e-05", "\"vx\":NaN")).empty());
  EXPECT_TRUE(p.feed(with("\"altitude\":0.4949815273284912", "\"altitude\":Infinity")).empty());
  EXPECT_TRUE(p.feed(with("\"fom\":0.00016016385052353144", "\"fom\":-Infinity")).empty());
  EXPECT_TRUE(p.feed(with("-3.3937477272871774e-09", "NaN")).empty());  // inside the covariance
  EXPECT_EQ(p.stats().non_finite, 4u) << p.last_error();
  // An integer field out of its range.
  EXPECT_TRUE(p.feed(with("\"time_of_validity\":1638191471563017", "\"time_of_validity\":-5")).empty());
  EXPECT_TRUE(p.feed(with("\"time_of_validity\":1638191471563017", "\"time_of_validity\":18446744073709551615")).empty());
  EXPECT_TRUE(p.feed(with("\"status\":0", "\"status\":4294967296")).empty());
  EXPECT_EQ(p.stats().non_finite, 7u) << p.last_error();
  // "NaN" inside a string is text, not a number: the line stays valid.
  EXPECT_EQ(p.feed(with("\"format\":\"json_v3.1\"", "\"format\":\"NaN-Infinity\"")).size(), 1u);
  // A non-integral number where an integer belongs; an integral float is accepted.
  EXPECT_TRUE(p.feed(with("\"status\":0", "\"status\":1.5")).empty());
  EXPECT_EQ(p.stats().wrong_type, 1u);
  EXPECT_EQ(only<VelocityReport>(p.feed(with("\"status\":0", "\"status\":1.0"))).status, 1);
  // 1e999 overflows a double: nlohmann refuses the line as JSON.
  EXPECT_TRUE(p.feed(with("\"vx\":-3.713480691658333e-05", "\"vx\":1e999")).empty());
  EXPECT_EQ(p.stats().malformed_json, 1u);
  EXPECT_EQ(p.stats().lines, accepted(p.stats()) + p.stats().rejected());
}

TEST(DvlProtocol, MalformedLinesAreCountedAndSkipped) {
  const std::string good = json::parse(testdata::kVelocityV31).dump() + "\n";
  ReportParser p;
  std::vector<Report> got;
  const auto feed = [&](const std::string& s) {
    for (Report& r : p.feed(s)) got.push_back(std::move(r));
  };
  feed(good.substr(0, good.size() / 2) + "\n");  // truncated JSON, then the line ended
  feed("\x01\x02\xff\xfe garbage \x80\x81{}[\n");  // binary garbage
  feed("[1, 2, 3]\n");                             // JSON, not an object
  feed("\"velocity\"\n");
  feed("{\"type\": \"imu\", \"format\": \"json_v3.1\"}\n");  // a type netpen does not know
  feed("{\"format\": \"json_v3.1\"}\n");                     // no type at all
  json three = json::parse(good);
  three["transducers"].erase(3);
  feed(three.dump() + "\n");                                  // 3 beams
  json not_list = json::parse(good);
  not_list["covariance"] = {1, 2, 3};
  feed(not_list.dump() + "\n");                               // covariance not 3x3
  feed("\n\r\n   \n");                                        // blank lines: ignored, not counted
  feed(good);
  const ParserStats& s = p.stats();
  EXPECT_EQ(s.malformed_json, 4u);
  EXPECT_EQ(s.unknown_type, 1u);
  EXPECT_EQ(s.missing_fields, 1u);
  EXPECT_EQ(s.wrong_type, 2u);
  EXPECT_EQ(s.lines, 9u);
  EXPECT_EQ(s.lines, accepted(s) + s.rejected());
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(std::get<VelocityReport>(got[0]).time_of_validity_us, 1638191471563017);
}

TEST(DvlProtocol, FramingAcrossReads) {
  const std::string line = one_line(testdata::kVelocityV31);
  // Split at every byte: exactly one report, from the read that completes the line.
  for (std::size_t cut = 0; cut <= line.size(); ++cut) {
    ReportParser p;
    const auto first = p.feed(line.substr(0, cut));
    const auto second = p.feed(line.substr(cut));
    ASSERT_EQ(first.size() + second.size(), 1u) << cut;
    EXPECT_EQ(first.size(), cut == line.size() ? 1u : 0u) << cut;
    EXPECT_EQ(p.pending_bytes(), 0u);
  }
  // Two reports and half of a third in one read, CRLF endings (a trailing '\r' is dropped).
  ReportParser p;
  const std::string dr = one_line(testdata::kDeadReckoningV31);
  std::string crlf = line;
  crlf.insert(crlf.size() - 1, "\r");
  const auto both = p.feed(crlf + dr + dr.substr(0, 40));
  ASSERT_EQ(both.size(), 2u);
  EXPECT_TRUE(std::holds_alternative<VelocityReport>(both[0]));
  EXPECT_TRUE(std::holds_alternative<DeadReckoningReport>(both[1]));
  EXPECT_EQ(p.pending_bytes(), 40u);
  EXPECT_EQ(p.feed(dr.substr(40)).size(), 1u);
  // reset() drops an unfinished line, so it is never glued to what follows.
  p.feed(dr.substr(0, 40));
  p.reset();
  EXPECT_EQ(p.stats().dropped_partial, 40u);
  EXPECT_EQ(p.feed(line).size(), 1u);
  EXPECT_EQ(p.stats().rejected(), 0u);
}

TEST(DvlProtocol, OverlongLinesAreDroppedWhole) {
  const std::string good = json::parse(testdata::kDeadReckoningV31).dump();
  const std::size_t limit = good.size() + 10;
  ReportParser p(limit);
  // Exactly at the limit (padded with JSON whitespace): accepted. One byte more: dropped.
  EXPECT_EQ(p.feed(good + std::string(10, ' ') + "\n").size(), 1u);
  EXPECT_TRUE(p.feed(good + std::string(11, ' ') + "\n").empty());
  EXPECT_EQ(p.stats().overlong_lines, 1u);
  // A long line arriving in small reads is counted once, its tail (with a valid-looking report) is not
  // parsed, and the line after it is.
  std::string huge = "{\"pad\":\"" + std::string(5 * limit, 'x') + "\"," + good.substr(1) + "\n";
  std::vector<Report> got;
  for (std::size_t at = 0; at < huge.size(); at += 7) {
    for (Report& r : p.feed(huge.substr(at, 7))) got.push_back(std::move(r));
    EXPECT_LE(p.pending_bytes(), limit);
  }
  EXPECT_TRUE(got.empty());
  EXPECT_EQ(p.stats().overlong_lines, 2u);
  EXPECT_EQ(p.feed(good + "\n").size(), 1u);
  EXPECT_EQ(p.stats().lines, 4u);
  EXPECT_EQ(p.stats().lines, accepted(p.stats()) + p.stats().rejected());
}

// ---- encode ---------------------------------------------------------------------------------------

std::vector<std::string> keys_in_order(const ordered_json& j) {
  std::vector<std::string> out;
  for (const auto& [key, value] : j.items()) out.push_back(key);
  return out;
}

// encode writes the fields the document's examples show, in the same order, with the same types.
TEST(DvlProtocol, EncodeWritesTheDocumentedFieldsInOrder) {
  ReportParser p;
  for (const char* text : {testdata::kVelocityV31, testdata::kDeadReckoningV31, testdata::kResponseGetConfig,
                           testdata::kResponseSetConfig, testdata::kVelocityV1, testdata::kDeadReckoningV2}) {
    const auto reports = p.feed(one_line(text));
    ASSERT_EQ(reports.size(), 1u);
    const std::string line = std::visit([](const auto& r) { return encode(r); }, reports[0]);
    ASSERT_EQ(line.back(), '\n');
    EXPECT_EQ(line.find('\n'), line.size() - 1);
    const ordered_json documented = ordered_json::parse(text);
    const ordered_json written = ordered_json::parse(line);
    EXPECT_EQ(keys_in_order(written), keys_in_order(documented)) << line;
    for (const auto& [key, value] : documented.items()) {
      EXPECT_EQ(written[key].type_name(), std::string(value.type_name())) << key;
    }
    if (documented.contains("transducers")) {
      EXPECT_EQ(keys_in_order(written["transducers"][0]), keys_in_order(documented["transducers"][0]));
    }
    // And the numbers are the document's (to the double each parses to).
    EXPECT_EQ(json::parse(line), json::parse(text)) << line;
  }
}

TEST(DvlProtocol, EncodeParseRoundTripIsExact) {
  std::mt19937_64 rng(17);
  // Doubles across magnitudes, including ones with 17 significant digits and subnormals.
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-1070, 1000);  // binary exponents: 1e-322 .. 1e301
  const auto any = [&] { return std::ldexp(mantissa(rng), exponent(rng)); };
  std::uniform_int_distribution<std::int64_t> micros(0, std::numeric_limits<std::int64_t>::max());
  ReportParser p;
  for (int trial = 0; trial < 300; ++trial) {
    VelocityReport v;
    v.time_ms = any();
    v.v_D_m_s = Eigen::Vector3d(any(), any(), any());
    v.fom = any();
    for (int i = 0; i < 9; ++i) v.covariance(i / 3, i % 3) = any();
    v.altitude_m = any();
    v.velocity_valid = (trial % 2) == 0;
    v.status = trial - 150;
    v.time_of_validity_us = micros(rng);
    v.time_of_transmission_us = micros(rng);
    for (std::size_t k = 0; k < 4; ++k) {
      v.transducers[k] = Transducer{static_cast<int>(k), any(), any(), any(), any(), (trial + k) % 3 != 0};
    }
    v.format = trial % 5 == 0 ? "json_v3" : "json_v3.1";
    DeadReckoningReport d;
    d.ts_s = any();
    d.p_m = Eigen::Vector3d(any(), any(), any());
    d.std_m = any();
    d.rpy_deg = Eigen::Vector3d(any(), any(), any());
    d.status = trial % 2;
    Response r;
    r.response_to = "get_config";
    r.success = trial % 2 == 1;
    r.error_message = trial % 2 == 1 ? "" : "quote \" backslash \\ newline \n tab \t unicode \xc3\xa6";
    r.result = trial % 3 == 0 ? json(nullptr) : json{{"speed_of_sound", any()}, {"range_mode", "auto"}};

    const auto reports = p.feed(encode(v) + encode(d) + encode(r));
    ASSERT_EQ(reports.size(), 3u) << p.last_error();
    const auto& v2 = std::get<VelocityReport>(reports[0]);
    EXPECT_EQ(v2.time_ms, v.time_ms);
    EXPECT_EQ(v2.v_D_m_s, v.v_D_m_s);
    EXPECT_EQ(v2.fom, v.fom);
    EXPECT_EQ(v2.covariance, v.covariance);
    EXPECT_EQ(v2.altitude_m, v.altitude_m);
    EXPECT_EQ(v2.velocity_valid, v.velocity_valid);
    EXPECT_EQ(v2.status, v.status);
    EXPECT_EQ(v2.time_of_validity_us, v.time_of_validity_us);
    EXPECT_EQ(v2.time_of_transmission_us, v.time_of_transmission_us);
    EXPECT_EQ(v2.format, v.format);
    for (std::size_t k = 0; k < 4; ++k) {
      EXPECT_EQ(v2.transducers[k].id, v.transducers[k].id);
      EXPECT_EQ(v2.transducers[k].velocity_m_s, v.transducers[k].velocity_m_s);
      EXPECT_EQ(v2.transducers[k].distance_m, v.transducers[k].distance_m);
      EXPECT_EQ(v2.transducers[k].rssi_dbm, v.transducers[k].rssi_dbm);
      EXPECT_EQ(v2.transducers[k].nsd_dbm, v.transducers[k].nsd_dbm);
      EXPECT_EQ(v2.transducers[k].beam_valid, v.transducers[k].beam_valid);
    }
    const auto& d2 = std::get<DeadReckoningReport>(reports[1]);
    EXPECT_EQ(d2.ts_s, d.ts_s);
    EXPECT_EQ(d2.p_m, d.p_m);
    EXPECT_EQ(d2.std_m, d.std_m);
    EXPECT_EQ(d2.rpy_deg, d.rpy_deg);
    EXPECT_EQ(d2.status, d.status);
    EXPECT_EQ(d2.format, d.format);
    const auto& r2 = std::get<Response>(reports[2]);
    EXPECT_EQ(r2.response_to, r.response_to);
    EXPECT_EQ(r2.success, r.success);
    EXPECT_EQ(r2.error_message, r.error_message);
    EXPECT_EQ(r2.result, r.result);
  }
  EXPECT_EQ(p.stats().rejected(), 0u);
}

TEST(DvlProtocol, EncodedNonFiniteValuesAreRejectedNotMisread) {
  ReportParser p;
  VelocityReport v;
  v.v_D_m_s.y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(encode(v).find("\"vy\":null"), std::string::npos);
  EXPECT_TRUE(p.feed(encode(v)).empty());
  DeadReckoningReport d;
  d.rpy_deg.z() = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(p.feed(encode(d)).empty());
  EXPECT_EQ(p.stats().non_finite, 2u);
}

TEST(DvlProtocol, CommandLinesAreTheDocumentedOnes) {
  // The document's command examples, byte for byte (compact form).
  EXPECT_EQ(command_line("calibrate_gyro"), "{\"command\":\"calibrate_gyro\"}\n");
  EXPECT_EQ(command_line("trigger_ping"), "{\"command\":\"trigger_ping\"}\n");
  EXPECT_EQ(command_line("set_config", json{{"speed_of_sound", 1480}}),
            "{\"command\":\"set_config\",\"parameters\":{\"speed_of_sound\":1480}}\n");
  // The document writes {"command": "reset_dead_reckoning"} with a space; the JSON is the same.
  EXPECT_EQ(json::parse(command_line("reset_dead_reckoning")), json::parse("{\"command\": \"reset_dead_reckoning\"}"));

  const auto c = parse_command(command_line("set_config", json{{"speed_of_sound", 1480}}));
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->command, "set_config");
  EXPECT_EQ(c->parameters.at("speed_of_sound").get<int>(), 1480);
  const auto g = parse_command("{\"command\": \"get_config\"}\r\n");
  ASSERT_TRUE(g.has_value());
  EXPECT_EQ(g->command, "get_config");
  EXPECT_TRUE(g->parameters.is_null());
  EXPECT_FALSE(parse_command("{\"command\": 3}").has_value());
  EXPECT_FALSE(parse_command("{\"command\": \"set_config\", \"parameters\": [1]}").has_value());
  EXPECT_FALSE(parse_command("wcr").has_value());  // the serial protocol's reset, not JSON
}

// ---- into netpen ----------------------------------------------------------------------------------

TEST(DvlProtocol, ToDvlSampleIsValidOnlyWhenTheDvlSaysSoAndFinite) {
  ReportParser p;
  const VelocityReport r = only<VelocityReport>(p.feed(one_line(testdata::kVelocityV31)));
  const DvlSample s = to_dvl_sample(r, 123456789);
  EXPECT_EQ(s.stamp, 123456789);
  EXPECT_TRUE(s.valid);
  EXPECT_EQ(s.velocity_m_s, r.v_D_m_s);  // still in the DVL frame: the EKF applies X_BD

  VelocityReport lost = r;
  lost.velocity_valid = false;
  const DvlSample l = to_dvl_sample(lost, 5);
  EXPECT_FALSE(l.valid);
  EXPECT_EQ(l.velocity_m_s, Eigen::Vector3d::Zero());

  for (int axis = 0; axis < 3; ++axis) {
    VelocityReport nan = r;
    nan.v_D_m_s(axis) = std::numeric_limits<double>::quiet_NaN();
    EXPECT_FALSE(to_dvl_sample(nan, 5).valid) << axis;
    EXPECT_TRUE(to_dvl_sample(nan, 5).velocity_m_s.allFinite());
  }
}

TEST(DvlProtocol, ValidityStampRemovesTheDvlsOwnDelay) {
  ReportParser p;
  const VelocityReport r = only<VelocityReport>(p.feed(one_line(testdata::kVelocityV31)));
  // The example: transmitted 1638191471752336 - 1638191471563017 = 189319 µs after the ping's centre.
  const Time arrival = 1'000'000'000'000;
  EXPECT_EQ(validity_stamp(r, arrival), arrival - 189'319'000);
  EXPECT_EQ(validity_stamp(r, arrival, 0.1), arrival);  // more than the allowed delay: arrival
  VelocityReport old = r;
  old.time_of_validity_us = 0;  // json_v1/v2: not given
  EXPECT_EQ(validity_stamp(old, arrival), arrival);
  VelocityReport backwards = r;
  backwards.time_of_transmission_us = r.time_of_validity_us - 1;
  EXPECT_EQ(validity_stamp(backwards, arrival), arrival);
}

}  // namespace
}  // namespace netpen::dvl
