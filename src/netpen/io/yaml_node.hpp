#pragma once
// Strict, validated YAML reading for every netpen config.
//
// A YamlNode wraps a yaml-cpp node with the file it came from and its key path, so that every
// error reads `file:line: key.path: what is wrong`. Maps track which keys were read;
// `expect_done()` rejects any key the parser did not consume, so typos never pass silently.
// Numbers are checked finite, and optionally against a range, before they reach the numerics.
// Loading rejects what yaml-cpp would accept silently: a key given twice in one map (both lines
// named), a list or map used as a key, and a second document ('---') in the file. A getter that
// finds the wrong kind of node says what it found ("expected a number, got a list").
//
// Typical parser:
//   VehicleParams p;
//   p.mass_kg = node.get_double("mass_kg", Range::positive());
//   p.name = node.get_string("name", "bluerov2");   // optional with default
//   node.expect_done();
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <yaml-cpp/yaml.h>

namespace netpen::io {

// Thrown for any invalid configuration or data file; what() is the full user-facing message.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// An inclusive or exclusive numeric range for validation.
struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_exclusive = false;
  bool max_exclusive = false;

  static Range any() { return {}; }
  static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
  static Range non_negative() { return {0.0, std::numeric_limits<double>::infinity(), false, false}; }
  static Range closed(double lo, double hi) { return {lo, hi, false, false}; }
  bool contains(double v) const;
  std::string describe() const;
};

class YamlNode {
 public:
  // Loads and parses a file; a missing file or a syntax error is a ConfigError naming the file.
  static YamlNode load_file(const std::filesystem::path& path);
  // Parses text; `source_name` stands in for the file name in messages.
  static YamlNode parse_string(const std::string& text, const std::string& source_name);

  YamlNode(YAML::Node node, std::filesystem::path file, std::string key_path);

  const std::filesystem::path& file() const { return file_; }
  const std::string& key_path() const { return key_path_; }
  int line() const;  // 1-based, 0 if unknown
  bool is_map() const { return node_.IsMap(); }
  bool is_sequence() const { return node_.IsSequence(); }
  bool is_scalar() const { return node_.IsScalar(); }
  const YAML::Node& raw() const { return node_; }

  // --- maps ---
  bool has(const std::string& key) const;
  YamlNode at(const std::string& key) const;                   // required child
  std::optional<YamlNode> find(const std::string& key) const;  // optional child
  // Keys present in this map, in file order (marks none as read).
  std::vector<std::string> keys() const;

  double get_double(const std::string& key, const Range& range = Range::any()) const;
  double get_double(const std::string& key, double fallback, const Range& range) const;
  int get_int(const std::string& key, const Range& range = Range::any()) const;
  int get_int(const std::string& key, int fallback, const Range& range) const;
  bool get_bool(const std::string& key) const;
  bool get_bool(const std::string& key, bool fallback) const;
  std::string get_string(const std::string& key) const;
  std::string get_string(const std::string& key, const std::string& fallback) const;
  // A string that must be one of `allowed`.
  std::string get_enum(const std::string& key, const std::vector<std::string>& allowed) const;
  std::string get_enum(const std::string& key, const std::vector<std::string>& allowed,
                       const std::string& fallback) const;
  // A fixed-length (expected_size > 0) or any-length (expected_size = 0) list of numbers.
  std::vector<double> get_doubles(const std::string& key, std::size_t expected_size = 0,
                                  const Range& range = Range::any()) const;
  Eigen::Vector3d get_vector3(const std::string& key, const Range& range = Range::any()) const;
  // A path relative to this file's folder (absolute paths are kept).
  std::filesystem::path get_path(const std::string& key) const;

  // --- this node as a value (for sequence elements) ---
  double as_double(const Range& range = Range::any()) const;
  int as_int(const Range& range = Range::any()) const;
  std::string as_string() const;
  std::vector<double> as_doubles(std::size_t expected_size = 0, const Range& range = Range::any()) const;

  // --- sequences ---
  std::size_t size() const;
  YamlNode operator[](std::size_t i) const;

  // Throws for every key of this map that no getter read. Call at the end of each map parser.
  void expect_done() const;
  // Marks a key as read without reading it (for keys handled elsewhere).
  void mark_used(const std::string& key) const;

  // Throws ConfigError "file:line: key.path[.key]: message".
  [[noreturn]] void fail(const std::string& message) const;
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;

 private:
  YamlNode child(const std::string& key) const;
  std::string child_path(const std::string& key) const;
  std::string location(int line) const;
  void require_map() const;
  std::string key_text(const YAML::Node& key) const;  // a map key as text; a list or map key is an error

  YAML::Node node_;
  std::filesystem::path file_;
  std::string key_path_;
  std::shared_ptr<std::set<std::string>> used_;
};

}  // namespace netpen::io
