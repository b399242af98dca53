#include "netpen/io/csv.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace netpen::io {

CsvWriter::CsvWriter(const std::filesystem::path& path, const std::vector<std::string>& header)
    : path_(path), columns_(header.size()) {
  std::error_code ec;
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path(), ec);
  file_ = std::fopen(path.c_str(), "w");
  if (!file_) throw std::runtime_error(path.string() + ": cannot write: " + std::strerror(errno));
  // Line-buffered: every row reaches the OS as it is written (one write per row), so a process killed
  // at any moment (SIGKILL) leaves the file readable up to its last complete row.
  std::setvbuf(file_, nullptr, _IOLBF, std::size_t{1} << 12);
  for (std::size_t i = 0; i < header.size(); ++i) std::fprintf(file_, "%s%s", i ? "," : "", header[i].c_str());
  std::fputc('\n', file_);
  if (std::ferror(file_)) {
    const int err = errno;
    std::fclose(file_);
    file_ = nullptr;
    throw std::runtime_error(path.string() + ": write failed: " + std::strerror(err));
  }
}

CsvWriter::~CsvWriter() {
  if (file_) std::fclose(file_);
}

void CsvWriter::write_row(const std::vector<double>& values) {
  if (values.size() != columns_) {
    throw std::invalid_argument(path_.string() + ": row has " + std::to_string(values.size()) + " values, header has " +
                                std::to_string(columns_));
  }
  // std::to_chars(general, 9) is printf's %.9g, byte for byte, at a fraction of the cost (the SIL
  // log writes ~2000 numbers per simulated second).
  row_.clear();
  char buf[32];
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i) row_.push_back(',');
    const auto r = std::to_chars(buf, buf + sizeof buf, values[i], std::chars_format::general, 9);
    row_.append(buf, r.ptr);
  }
  row_.push_back('\n');
  // Line-buffered, fwrite hands the row to the OS at once; a failed write may still report the full
  // count (the bytes stayed in the buffer), so the stream's error flag decides.
  if (std::fwrite(row_.data(), 1, row_.size(), file_) != row_.size() || std::ferror(file_)) {
    throw std::runtime_error(path_.string() + ": write failed: " + std::strerror(errno));
  }
}

void CsvWriter::flush() {
  if (std::fflush(file_) != 0) throw std::runtime_error(path_.string() + ": write failed: " + std::strerror(errno));
}

int CsvTable::column(const std::string& name) const {
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) return static_cast<int>(i);
  }
  return -1;
}

CsvTable read_csv(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path.string() + ": cannot open: " + std::strerror(errno));
  CsvTable t;
  std::string line;
  int line_no = 0;
  auto split = [](const std::string& s) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    std::string cell;
    while (std::getline(ss, cell, ',')) out.push_back(cell);
    if (!s.empty() && s.back() == ',') out.emplace_back();
    return out;
  };
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    if (t.header.empty()) {
      t.header = split(line);
      continue;
    }
    const auto cells = split(line);
    if (cells.size() != t.header.size()) {
      throw std::runtime_error(path.string() + ":" + std::to_string(line_no) + ": expected " +
                               std::to_string(t.header.size()) + " columns, found " + std::to_string(cells.size()));
    }
    std::vector<double> row;
    row.reserve(cells.size());
    for (std::size_t c = 0; c < cells.size(); ++c) {
      char* end = nullptr;
      const double v = std::strtod(cells[c].c_str(), &end);
      if (cells[c].empty() || end == cells[c].c_str() || *end != '\0' || !std::isfinite(v)) {
        throw std::runtime_error(path.string() + ":" + std::to_string(line_no) + ": column '" + t.header[c] +
                                 "': not a finite number: '" + cells[c] + "'");
      }
      row.push_back(v);
    }
    t.rows.push_back(std::move(row));
  }
  if (t.header.empty()) throw std::runtime_error(path.string() + ": empty file, expected a header line");
  return t;
}

}  // namespace netpen::io
