// netpen's types against real ROS 2 data (../shared/testdata/ros2bags, see its README): for every
// message whose type netpen defines, decode, re-encode and compare the bytes; and compare netpen's
// schema text with the file's. Prints the per-type table.
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <map>
#include <set>
#include <utility>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "netpen/mcap/reader.hpp"
#include "netpen/ros2msg/messages.hpp"

namespace netpen::ros2msg {
namespace {

std::filesystem::path bags() { return std::filesystem::path(NETPEN_SHARED_DIR) / "testdata" / "ros2bags"; }

// Definition text without comments, blank lines, default values and spaces around '=' (how the rosbags
// writer stores .msg files; rosbag2 stores them verbatim).
std::string normalize(const std::string& text) {
  std::istringstream in(text);
  std::string line, out;
  while (std::getline(in, line)) {
    if (line.rfind("====", 0) != 0) line = line.substr(0, line.find('#'));
    std::istringstream words(line);
    std::vector<std::string> w;
    for (std::string x; words >> x;) w.push_back(x);
    if (w.empty()) continue;
    std::string joined;
    for (const auto& x : w) joined += (joined.empty() ? "" : " ") + x;
    const auto eq = joined.find('=');
    if (eq != std::string::npos && joined.rfind("====", 0) != 0) {  // a constant: TYPE NAME=VALUE
      std::string lhs = joined.substr(0, eq), rhs = joined.substr(eq + 1);
      while (!lhs.empty() && lhs.back() == ' ') lhs.pop_back();
      while (!rhs.empty() && rhs.front() == ' ') rhs.erase(0, 1);
      joined = lhs + "=" + rhs;
    } else if (w.size() >= 3 && w[0] != "MSG:") {  // a field with a default value
      joined = w[0] + " " + w[1];
    }
    out += joined + "\n";
  }
  return out;
}

struct Row {
  std::string file;
  std::size_t messages = 0, identical = 0, padding_only = 0, decode_failed = 0, differ = 0;
  std::string schema;  // "identical", "same after normalizing comments/defaults", "DIFFERS"
};

// Decodes and re-encodes one message of the type named `name`; false if netpen has no such type.
bool check_message(const std::string& name, std::span<const std::uint8_t> bytes, const std::string& schema_data, Row& row,
                   std::string& first_problem) {
  bool known = false;
  for_each_message_type([&]<class T>() {
    if (known || T::kTypeName != name) return;
    known = true;
    if (row.schema.empty()) {
      const std::string ours = schema_text<T>();
      row.schema = ours == schema_data ? "identical"
                   : normalize(ours) == normalize(schema_data) ? "same after normalizing comments/defaults"
                                                              : "DIFFERS";
      if (row.schema == "DIFFERS" && first_problem.empty()) first_problem = name + " schema:\n" + ours + "\n---- file:\n" + schema_data;
    }
    ++row.messages;
    T msg{};
    const CdrStatus st = decode(bytes, msg);
    if (!st) {
      ++row.decode_failed;
      if (first_problem.empty()) first_problem = name + ": " + st.message();
      return;
    }
    std::vector<std::uint8_t> again;
    std::vector<std::size_t> padding;
    encode(msg, again, &padding);
    if (std::equal(again.begin(), again.end(), bytes.begin(), bytes.end())) {
      ++row.identical;
      return;
    }
    // Alignment bytes carry no value; some serializers leave them uninitialized.
    bool only_padding = again.size() == bytes.size();
    for (std::size_t i = 0; only_padding && i < again.size(); ++i)
      if (again[i] != bytes[i] && !std::binary_search(padding.begin(), padding.end(), i)) only_padding = false;
    if (only_padding) {
      ++row.padding_only;
    } else {
      ++row.differ;
      if (first_problem.empty()) first_problem = name + ": re-encoded bytes differ (" + std::to_string(again.size()) + " vs " + std::to_string(bytes.size()) + ")";
    }
  });
  return known;
}

TEST(RealRos2Bags, EveryNetpenTypeDecodesAndReencodesByteForByte) {
  if (!std::filesystem::exists(bags())) GTEST_SKIP() << "no " << bags() << " (shared test data absent)";
  std::map<std::pair<std::string, std::string>, Row> rows;  // by (type, file)
  std::map<std::string, std::size_t> not_defined;
  std::string first_problem;
  for (const char* file : {"test_bag_mcap.mcap", "talker.mcap", "cdr_test_0.mcap"}) {
    mcap::McapReader r = mcap::McapReader::open(bags() / file);
    r.read_messages([&](const mcap::MessageView& m) {
      const auto s = r.schemas().find(m.channel->schema_id);
      ASSERT_NE(s, r.schemas().end());
      ASSERT_EQ(m.channel->message_encoding, "cdr");
      const auto key = std::make_pair(s->second.name, std::string(file));
      Row& row = rows[key];
      row.file = file;
      if (!check_message(s->second.name, m.data, s->second.data, row, first_problem)) {
        rows.erase(key);
        ++not_defined[s->second.name];
      }
    });
  }
  std::size_t total = 0, same = 0;
  std::ostringstream table;
  table << "| type | file | messages checked | byte-identical | identical but for padding bytes | schema text |\n"
        << "|---|---|---|---|---|---|\n";
  std::set<std::string> types;
  for (const auto& [key, row] : rows) {
    const std::string& type = key.first;
    types.insert(type);
    table << "| " << type << " | " << row.file << " | " << row.messages << " | " << row.identical << " | "
          << row.padding_only << " | " << row.schema << " |\n";
    total += row.messages;
    same += row.identical + row.padding_only;
    EXPECT_EQ(row.decode_failed, 0u) << type;
    EXPECT_EQ(row.differ, 0u) << type;
    EXPECT_NE(row.schema, "DIFFERS") << type;
    if (row.file == std::string("test_bag_mcap.mcap")) {
      EXPECT_EQ(row.schema, "identical") << type;
    }
  }
  std::cout << table.str() << "\n" << types.size() << " netpen types found in the files, " << total << " messages, "
            << same << " re-encoded identically; " << not_defined.size() << " types in the files netpen does not define.\n";
  EXPECT_TRUE(first_problem.empty()) << first_problem;
  EXPECT_GE(types.size(), 30u) << "test_bag_mcap.mcap should exercise most of netpen's types";
  EXPECT_EQ(same, total);
}

}  // namespace
}  // namespace netpen::ros2msg
