#pragma once
// AtomicOutputFile: the streaming form of write_file_atomic (atomic_file.hpp), for outputs too large to
// hold in memory (an MCAP log). Bytes go to a temporary file in the target's folder; commit() flushes,
// fsyncs and renames it over the target. Destroyed without commit() (an exception, a crash), it removes
// the temporary file, so the target is either the old file or the whole new one, never a partial one.
//
// Staging::kInPlace is for logs that must survive their writer being killed (a run's run.mcap): the
// target itself is truncated at construction and written directly; flush() hands the buffered bytes to
// the OS, so a SIGKILL after it loses nothing flushed; commit() flushes, fsyncs and closes. A writer
// destroyed without commit() leaves the partial file (a format that can be read up to its damage, as
// MCAP is, is the point of this mode).
#include <cstddef>
#include <cstdio>
#include <filesystem>

namespace netpen::io {

class AtomicOutputFile {
 public:
  // Creates the target's folder if needed and opens the temporary file; throws std::runtime_error
  // naming the path on failure.
  enum class Staging { kTemporary, kInPlace };
  explicit AtomicOutputFile(std::filesystem::path path, Staging staging = Staging::kTemporary);
  ~AtomicOutputFile();
  AtomicOutputFile(const AtomicOutputFile&) = delete;
  AtomicOutputFile& operator=(const AtomicOutputFile&) = delete;

  // Appends n bytes (buffered); throws std::runtime_error naming the path on a write error.
  void write(const void* data, std::size_t n);
  // Hands the buffered bytes to the OS (they then survive the process, not a power loss); throws
  // std::runtime_error naming the path on a write error.
  void flush();
  // Flushes, fsyncs and renames into place; throws std::runtime_error on failure (the target is then
  // untouched). No write() after commit().
  void commit();

  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  std::filesystem::path tmp_;  // == path_ in place
  std::FILE* file_ = nullptr;
};

}  // namespace netpen::io
