#include "netpen/io/atomic_stream.hpp"

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>

#include <unistd.h>

namespace netpen::io {

AtomicOutputFile::AtomicOutputFile(std::filesystem::path path, Staging staging) : path_(std::move(path)) {
  const std::filesystem::path dir = path_.has_parent_path() ? path_.parent_path() : std::filesystem::path(".");
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  tmp_ = staging == Staging::kInPlace ? path_ : dir / ("." + path_.filename().string() + ".tmp." + std::to_string(::getpid()));
  file_ = std::fopen(tmp_.c_str(), "wb");
  if (!file_) throw std::runtime_error(path_.string() + ": cannot write: " + std::strerror(errno));
  std::setvbuf(file_, nullptr, _IOFBF, std::size_t{1} << 20);
}

AtomicOutputFile::~AtomicOutputFile() {
  if (file_) {
    std::fclose(file_);
    std::error_code ec;
    if (tmp_ != path_) std::filesystem::remove(tmp_, ec);  // in place, the partial file is the point
  }
}

void AtomicOutputFile::flush() {
  if (!file_) throw std::runtime_error(path_.string() + ": flush after commit");
  if (std::fflush(file_) != 0) throw std::runtime_error(path_.string() + ": write failed: " + std::strerror(errno));
}

void AtomicOutputFile::write(const void* data, std::size_t n) {
  if (!file_) throw std::runtime_error(path_.string() + ": write after commit");
  if (n != 0 && std::fwrite(data, 1, n, file_) != n)
    throw std::runtime_error(path_.string() + ": write failed: " + std::strerror(errno));
}

void AtomicOutputFile::commit() {
  if (!file_) throw std::runtime_error(path_.string() + ": committed twice");
  const bool ok = std::fflush(file_) == 0 && ::fsync(::fileno(file_)) == 0;
  int saved_errno = errno;
  const bool closed = std::fclose(file_) == 0;
  if (ok && !closed) saved_errno = errno;  // before the clean-up can overwrite it
  file_ = nullptr;
  std::error_code ec;
  if (!ok || !closed) {
    if (tmp_ != path_) std::filesystem::remove(tmp_, ec);
    throw std::runtime_error(path_.string() + ": write failed: " + std::strerror(saved_errno));
  }
  if (tmp_ == path_) return;
  std::filesystem::rename(tmp_, path_, ec);
  if (ec) {
    std::filesystem::remove(tmp_, ec);
    throw std::runtime_error(path_.string() + ": cannot rename temporary file into place: " + ec.message());
  }
}

}  // namespace netpen::io
