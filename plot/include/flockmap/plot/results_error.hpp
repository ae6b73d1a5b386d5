#pragma once

#include <cstddef>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace flockmap::plot {

/// A results-folder file that is missing or malformed. what() reads "FILE:LINE: REASON", or
/// "FILE: REASON" when no line applies (line 0).
class ResultsError : public std::runtime_error {
 public:
  ResultsError(const std::filesystem::path& file, std::size_t line, const std::string& reason);
  const std::filesystem::path& file() const { return file_; }
  std::size_t line() const { return line_; }
  const std::string& reason() const { return reason_; }

 private:
  std::filesystem::path file_;
  std::size_t line_;
  std::string reason_;
};

}  // namespace flockmap::plot
