#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace flockmap::plot {

/// A CSV file of numbers under a header row, held by column.
class CsvTable {
 public:
  /// Reads `file`. The header must name every column of `required` (other columns are checked
  /// but not kept); every later line must have one field per header column, each a number
  /// (`nan`, `inf` and `-inf` included). Blank lines are skipped, CRLF line ends accepted.
  /// Throws ResultsError naming the file and line.
  static CsvTable read(const std::filesystem::path& file, const std::vector<std::string>& required);

  const std::filesystem::path& file() const { return file_; }
  std::size_t rows() const { return lines_.size(); }
  /// @pre `name` was one of the required columns.
  const std::vector<double>& column(const std::string& name) const;
  /// The line number (from 1) in the file of row `row`, for messages.
  std::size_t line(std::size_t row) const { return lines_[row]; }

 private:
  std::filesystem::path file_;
  std::vector<std::string> names_;
  std::vector<std::vector<double>> columns_;
  std::vector<std::size_t> lines_;
};

}  // namespace flockmap::plot
