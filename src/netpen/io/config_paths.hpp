#pragma once
// Where netpen finds its shipped configuration, and how a bare name ("tank-line", "nfc") becomes a
// file. Order: an existing path as given; then $NETPEN_CONFIG_DIR/<kind>/<name>.yaml; then the
// config/ folder of the source tree netpen was built from.
#include <filesystem>
#include <string>
#include <vector>

namespace netpen::io {

class YamlNode;

std::filesystem::path config_dir();

// The path under `key` of `node` (relative to node's file), which must name an existing file; a
// missing one is a ConfigError at that key's line ("file:line: key: file not found: PATH"), not a
// bare "cannot open" from the loader it is handed to.
std::filesystem::path existing_file(const YamlNode& node, const std::string& key);

// kind is a folder under config/: "scenarios", "controllers", "vehicles", "cameras", ...
// Throws ConfigError listing the available names when nothing matches.
std::filesystem::path resolve_config(const std::string& name_or_path, const std::string& kind);

// Names (file stems) available under config/<kind>/.
std::vector<std::string> available_configs(const std::string& kind);

}  // namespace netpen::io
