#include "io/csv.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <stdexcept>

#include "core/error.hpp"

namespace fluidize::io {

CsvWriter::CsvWriter(const std::filesystem::path& path, std::vector<std::string> header)
    : path_(path), header_(std::move(header)) {
  for (std::size_t i = 0; i < header_.size(); ++i) buffer_ += (i ? "," : "") + header_[i];
  buffer_ += '\n';
}

void CsvWriter::row(const std::vector<double>& values) {
  if (values.size() != header_.size())
    throw std::runtime_error(fmt::format("{}: row has {} values, header has {}", path_.string(),
                                         values.size(), header_.size()));
  for (std::size_t i = 0; i < values.size(); ++i)
    if (!std::isfinite(values[i]))
      throw std::runtime_error(fmt::format("{}: non-finite value in column {} of row {}",
                                           path_.string(), header_[i], rows_ + 1));
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i) buffer_ += ',';
    fmt::format_to(std::back_inserter(buffer_), "{:.17g}", values[i]);
  }
  buffer_ += '\n';
  ++rows_;
}

void CsvWriter::checkpoint() { write_text_atomic(path_, buffer_); }

void CsvWriter::restore(std::string text, std::size_t rows) {
  std::string header;
  for (std::size_t i = 0; i < header_.size(); ++i) header += (i ? "," : "") + header_[i];
  header += '\n';
  if (text.compare(0, header.size(), header) != 0)
    throw std::runtime_error(fmt::format("{}: the checkpoint's table has other columns than this build writes", path_.string()));
  buffer_ = std::move(text);
  rows_ = rows;
}

void CsvWriter::close() { write_text_atomic(path_, buffer_); }

const std::vector<double>* CsvTable::column(const std::string& name) const {
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return &columns[i];
  return nullptr;
}

CsvTable read_csv(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::ifstream in(path);
  if (!in) throw bad_input(file, "file", file, "must be a readable CSV file");
  CsvTable t;
  std::string line;
  if (!std::getline(in, line)) throw bad_input(file, "line 1", "(empty)", "must be a header row");
  auto split = [](const std::string& l) {
    std::vector<std::string> cells;
    std::size_t a = 0;
    for (;;) {
      const std::size_t b = l.find(',', a);
      cells.push_back(l.substr(a, b == std::string::npos ? std::string::npos : b - a));
      if (b == std::string::npos) break;
      a = b + 1;
    }
    for (auto& c : cells)
      if (!c.empty() && c.back() == '\r') c.pop_back();
    return cells;
  };
  t.header = split(line);
  t.columns.assign(t.header.size(), {});
  int lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty() || line == "\r") continue;
    const auto cells = split(line);
    if (cells.size() != t.header.size())
      throw bad_input(file, fmt::format("line {}", lineno), fmt::format("{} cells", cells.size()),
                      fmt::format("must have {} cells like the header", t.header.size()));
    for (std::size_t i = 0; i < cells.size(); ++i) {
      double v = 0.0;
      const auto [ptr, ec] = std::from_chars(cells[i].data(), cells[i].data() + cells[i].size(), v);
      if (ec != std::errc() || ptr != cells[i].data() + cells[i].size())
        throw bad_input(file, fmt::format("line {} {}", lineno, t.header[i]), cells[i], "must be a number");
      t.columns[i].push_back(v);
    }
  }
  return t;
}

}  // namespace fluidize::io
