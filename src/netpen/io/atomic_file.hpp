#pragma once
// Atomic file output: write to a temporary file in the same folder, flush, then rename over the
// target, so a reader never sees a half-written file and a crash leaves the old file intact.
#include <filesystem>
#include <string>

namespace netpen::io {

// Throws std::runtime_error naming the path on any failure.
void write_file_atomic(const std::filesystem::path& path, const std::string& contents);

// Reads a whole file; throws std::runtime_error naming the path if it cannot be read.
std::string read_file(const std::filesystem::path& path);

}  // namespace netpen::io
