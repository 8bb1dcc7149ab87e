// CSV output with a header row. Rows are streamed to a temporary file and the file appears under
// its name only on close(), complete. Numbers are written with 17 significant digits so a reader
// recovers the doubles exactly; a non-finite value is refused (a NaN in an output is a defect).
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "io/atomic_file.hpp"

namespace fluidize::io {

class CsvWriter {
 public:
  CsvWriter(const std::filesystem::path& path, std::vector<std::string> header);
  /// One row; size must match the header. Throws std::runtime_error on a non-finite value.
  void row(const std::vector<double>& values);
  /// Makes the file visible under its name. Rows written so far become the file.
  void close();
  /// Rows written so far become visible now, and writing goes on (for long runs: a consistent
  /// file exists after each level).
  void checkpoint();
  /// The file's text so far (header and rows) and its row count, and putting them back (a run
  /// resumed from a checkpoint goes on with the rows it had then; the next checkpoint() rewrites
  /// the file, dropping rows written after it).
  [[nodiscard]] const std::string& text() const { return buffer_; }
  [[nodiscard]] std::size_t rows() const { return rows_; }
  void restore(std::string text, std::size_t rows);

 private:
  std::filesystem::path path_;
  std::vector<std::string> header_;
  std::string buffer_;
  std::size_t rows_ = 0;
};

/// A CSV file read back: its header and one column of numbers per header name.
struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<double>> columns;
  [[nodiscard]] std::size_t rows() const { return columns.empty() ? 0 : columns.front().size(); }
  /// The column of that name, or nullptr.
  [[nodiscard]] const std::vector<double>* column(const std::string& name) const;
};

/// Reads a CSV with a header row and numeric cells (what CsvWriter writes). Throws InputError
/// naming the file, the line and the cell on a missing file, a short row or a non-number.
CsvTable read_csv(const std::filesystem::path& path);

}  // namespace fluidize::io
