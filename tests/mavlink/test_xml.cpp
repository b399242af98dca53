// netpen's message table against the MAVLink XML definitions (../shared/testdata/mavlink, not part of
// the repository): for every message netpen implements, the id, the field names, types, array
// lengths and extension markers in XML order, the wire order derived from the XML, and CRC_EXTRA
// computed from the XML. Starts at ardupilotmega.xml (ArduSub's dialect) and follows <include>s.
// Skips when the folder is absent.
#include <gtest/gtest.h>
#include <tinyxml2.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "netpen/mavlink/crc.hpp"
#include "netpen/mavlink/message_table.hpp"

namespace netpen::mavlink {
namespace {

struct XmlField {
  std::string name;
  std::string type;  // element type as written, "uint8_t_mavlink_version" included
  int array_length = 0;
  bool extension = false;
};
struct XmlMessage {
  int id = -1;
  std::string file;
  std::vector<XmlField> fields;
};

std::filesystem::path xml_dir() { return std::filesystem::path(NETPEN_SHARED_DIR) / "testdata" / "mavlink"; }

int element_size(const std::string& type) {
  static const std::map<std::string, int> sizes = {
      {"char", 1},     {"int8_t", 1},   {"uint8_t", 1},  {"uint8_t_mavlink_version", 1},
      {"int16_t", 2},  {"uint16_t", 2}, {"int32_t", 4},  {"uint32_t", 4},
      {"float", 4},    {"int64_t", 8},  {"uint64_t", 8}, {"double", 8}};
  const auto it = sizes.find(type);
  return it == sizes.end() ? -1 : it->second;
}

// Reads `file` and, first, every file it includes (each once).
void load(const std::filesystem::path& file, std::set<std::string>& seen, std::map<std::string, XmlMessage>& out) {
  if (!seen.insert(file.filename().string()).second) return;
  tinyxml2::XMLDocument doc;
  ASSERT_EQ(doc.LoadFile(file.c_str()), tinyxml2::XML_SUCCESS) << file << ": " << doc.ErrorStr();
  const tinyxml2::XMLElement* root = doc.FirstChildElement("mavlink");
  ASSERT_NE(root, nullptr) << file;
  for (const auto* inc = root->FirstChildElement("include"); inc; inc = inc->NextSiblingElement("include")) {
    load(file.parent_path() / inc->GetText(), seen, out);
  }
  const auto* messages = root->FirstChildElement("messages");
  if (messages == nullptr) return;
  for (const auto* m = messages->FirstChildElement("message"); m; m = m->NextSiblingElement("message")) {
    XmlMessage msg;
    msg.id = m->IntAttribute("id", -1);
    msg.file = file.filename().string();
    bool extension = false;
    for (const auto* c = m->FirstChildElement(); c; c = c->NextSiblingElement()) {
      const std::string tag = c->Name();
      if (tag == "extensions") extension = true;
      if (tag != "field") continue;
      XmlField f;
      f.name = c->Attribute("name");
      f.type = c->Attribute("type");
      f.extension = extension;
      const auto bracket = f.type.find('[');
      if (bracket != std::string::npos) {
        f.array_length = std::stoi(f.type.substr(bracket + 1));
        f.type = f.type.substr(0, bracket);
      }
      msg.fields.push_back(f);
    }
    out[m->Attribute("name")] = msg;
  }
}

// The wire order as the MAVLink generator defines it, computed from the XML alone: non-extension
// fields sorted by element size descending (stable), then the extensions in XML order.
std::vector<std::string> xml_wire_order(const XmlMessage& m) {
  std::vector<XmlField> base, ext;
  for (const auto& f : m.fields) (f.extension ? ext : base).push_back(f);
  std::stable_sort(base.begin(), base.end(),
                   [](const XmlField& a, const XmlField& b) { return element_size(a.type) > element_size(b.type); });
  std::vector<std::string> out;
  for (const auto& f : base) out.push_back(f.name);
  for (const auto& f : ext) out.push_back(f.name);
  return out;
}

std::uint8_t xml_crc_extra(const std::string& name, const XmlMessage& m) {
  std::vector<XmlField> base;
  for (const auto& f : m.fields) {
    if (!f.extension) base.push_back(f);
  }
  std::stable_sort(base.begin(), base.end(),
                   [](const XmlField& a, const XmlField& b) { return element_size(a.type) > element_size(b.type); });
  std::uint16_t crc = crc_accumulate(std::string_view(name + " "), kCrcInit);
  for (const auto& f : base) {
    const std::string type = f.type == "uint8_t_mavlink_version" ? "uint8_t" : f.type;
    crc = crc_accumulate(std::string_view(type + " " + f.name + " "), crc);
    if (f.array_length) crc = crc_accumulate(static_cast<std::uint8_t>(f.array_length), crc);
  }
  return static_cast<std::uint8_t>((crc & 0xFF) ^ (crc >> 8));
}

TEST(MavlinkXml, TableMatchesTheDefinitions) {
  const auto dir = xml_dir();
  if (!std::filesystem::exists(dir / "ardupilotmega.xml")) {
    GTEST_SKIP() << dir << " has no ardupilotmega.xml: the MAVLink XML definitions are not there to check against";
  }
  std::set<std::string> seen;
  std::map<std::string, XmlMessage> xml;
  load(dir / "ardupilotmega.xml", seen, xml);
  ASSERT_TRUE(seen.count("common.xml") && seen.count("minimal.xml")) << "includes not followed";

  std::size_t checked = 0, fields_checked = 0;
  for (const MessageDef& def : kMessages) {
    SCOPED_TRACE(std::string(def.name));
    const auto it = xml.find(std::string(def.name));
    ASSERT_NE(it, xml.end()) << def.name << " is not in the XML";
    const XmlMessage& m = it->second;
    EXPECT_EQ(m.id, static_cast<int>(def.id));
    ASSERT_EQ(m.fields.size(), def.fields.size()) << "field count (" << m.file << ")";
    for (std::size_t i = 0; i < def.fields.size(); ++i) {
      const FieldDef& f = def.fields[i];
      EXPECT_EQ(m.fields[i].name, f.name) << "field " << i;
      EXPECT_EQ(m.fields[i].type, xml_type_name(f.type)) << f.name;
      EXPECT_EQ(m.fields[i].array_length, f.array_length) << f.name;
      EXPECT_EQ(m.fields[i].extension, f.extension) << f.name;
      ++fields_checked;
    }
    const MessageLayout& layout = layout_of(def);
    std::vector<std::string> netpen_order;
    for (std::size_t w = 0; w < layout.field_count; ++w) netpen_order.emplace_back(def.fields[layout.wire_order[w]].name);
    EXPECT_EQ(netpen_order, xml_wire_order(m));
    const std::uint8_t from_xml = xml_crc_extra(std::string(def.name), m);
    EXPECT_EQ(from_xml, def.crc_extra) << "CRC_EXTRA computed from the XML";
    EXPECT_EQ(compute_crc_extra(def), from_xml);
    ++checked;
  }
  EXPECT_EQ(checked, kMessageCount);
  std::printf("[ xml ] %zu messages (%zu fields) checked against %zu XML files from %s (%zu messages defined there)\n",
              checked, fields_checked, seen.size(), dir.c_str(), xml.size());
}

}  // namespace
}  // namespace netpen::mavlink
