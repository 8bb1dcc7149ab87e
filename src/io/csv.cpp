#include "io/csv.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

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

void CsvWriter::close() { write_text_atomic(path_, buffer_); }

}  // namespace fluidize::io
