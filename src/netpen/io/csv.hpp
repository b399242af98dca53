#pragma once
// A small streaming CSV writer with a fixed header. The file is line-buffered: each row is handed to
// the OS as it is written, so that a run killed at any moment (SIGKILL) leaves a valid file up to its
// last complete row (at most the row being written is cut).
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace netpen::io {

class CsvWriter {
 public:
  CsvWriter(const std::filesystem::path& path, const std::vector<std::string>& header);
  ~CsvWriter();
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;

  std::size_t columns() const { return columns_; }
  // Throws std::invalid_argument if the row length differs from the header's, and
  // std::runtime_error "path: write failed: reason" on a write error (a full disk).
  void write_row(const std::vector<double>& values);
  void flush();  // throws std::runtime_error on a write error

 private:
  std::FILE* file_ = nullptr;
  std::filesystem::path path_;
  std::size_t columns_ = 0;
  std::string row_;  // reused row buffer
};

// Reads a numeric CSV with a header line. Throws std::runtime_error "file:line: what" on a
// malformed row (wrong column count, a non-number).
struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  int column(const std::string& name) const;  // -1 if absent
};
CsvTable read_csv(const std::filesystem::path& path);

}  // namespace netpen::io
