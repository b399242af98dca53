#pragma once
// Where netpen finds its shipped configuration, and how a bare name ("tank-line", "nfc") becomes a
// file. Order: an existing path as given; then $NETPEN_CONFIG_DIR/<kind>/<name>.yaml; then the
// config/ folder of the source tree netpen was built from.
#include <filesystem>
#include <string>
#include <vector>

namespace netpen::io {

std::filesystem::path config_dir();

// kind is a folder under config/: "scenarios", "controllers", "vehicles", "cameras", ...
// Throws ConfigError listing the available names when nothing matches.
std::filesystem::path resolve_config(const std::string& name_or_path, const std::string& kind);

// Names (file stems) available under config/<kind>/.
std::vector<std::string> available_configs(const std::string& kind);

}  // namespace netpen::io
