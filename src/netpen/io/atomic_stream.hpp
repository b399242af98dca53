#pragma once
// AtomicOutputFile: the streaming form of write_file_atomic (atomic_file.hpp), for outputs too large to
// hold in memory (an MCAP log). Bytes go to a temporary file in the target's folder; commit() flushes,
// fsyncs and renames it over the target. Destroyed without commit() (an exception, a crash), it removes
// the temporary file, so the target is either the old file or the whole new one, never a partial one.
#include <cstddef>
#include <cstdio>
#include <filesystem>

namespace netpen::io {

class AtomicOutputFile {
 public:
  // Creates the target's folder if needed and opens the temporary file; throws std::runtime_error
  // naming the path on failure.
  explicit AtomicOutputFile(std::filesystem::path path);
  ~AtomicOutputFile();
  AtomicOutputFile(const AtomicOutputFile&) = delete;
  AtomicOutputFile& operator=(const AtomicOutputFile&) = delete;

  // Appends n bytes (buffered); throws std::runtime_error naming the path on a write error.
  void write(const void* data, std::size_t n);
  // Flushes, fsyncs and renames into place; throws std::runtime_error on failure (the target is then
  // untouched). No write() after commit().
  void commit();

  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  std::filesystem::path tmp_;
  std::FILE* file_ = nullptr;
};

}  // namespace netpen::io
