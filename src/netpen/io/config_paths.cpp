#include "netpen/io/config_paths.hpp"

#include <algorithm>
#include <cstdlib>

#include "netpen/io/yaml_node.hpp"

#ifndef NETPEN_CONFIG_DIR
#define NETPEN_CONFIG_DIR "config"
#endif

namespace netpen::io {

std::filesystem::path existing_file(const YamlNode& node, const std::string& key) {
  const std::filesystem::path p = node.get_path(key);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(p, ec)) node.fail(key, "file not found: " + p.string());
  return p;
}

std::filesystem::path config_dir() {
  if (const char* env = std::getenv("NETPEN_CONFIG_DIR"); env != nullptr && *env != '\0') return env;
  return NETPEN_CONFIG_DIR;
}

std::vector<std::string> available_configs(const std::string& kind) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(config_dir() / kind, ec)) {
    if (e.path().extension() == ".yaml") names.push_back(e.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::filesystem::path resolve_config(const std::string& name_or_path, const std::string& kind) {
  std::error_code ec;
  const std::filesystem::path given(name_or_path);
  if (std::filesystem::is_regular_file(given, ec)) return given;
  const bool looks_like_path = name_or_path.find('/') != std::string::npos || given.extension() == ".yaml";
  if (!looks_like_path) {
    const std::filesystem::path p = config_dir() / kind / (name_or_path + ".yaml");
    if (std::filesystem::is_regular_file(p, ec)) return p;
  }
  const std::string singular = (!kind.empty() && kind.back() == 's') ? kind.substr(0, kind.size() - 1) : kind;
  std::string list;
  for (const auto& n : available_configs(kind)) list += (list.empty() ? "" : ", ") + n;
  throw ConfigError((looks_like_path ? name_or_path + ": file not found" : "unknown " + singular + " name '" + name_or_path + "'") +
                    "; available " + kind + ": " + (list.empty() ? "(none found in " + (config_dir() / kind).string() + ")" : list));
}

}  // namespace netpen::io
