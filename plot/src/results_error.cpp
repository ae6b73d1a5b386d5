#include "flockmap/plot/results_error.hpp"

namespace flockmap::plot {

namespace {
std::string message(const std::filesystem::path& file, std::size_t line,
                    const std::string& reason) {
  std::string s = file.string();
  if (line > 0) s += ":" + std::to_string(line);
  return s + ": " + reason;
}
}  // namespace

ResultsError::ResultsError(const std::filesystem::path& file, std::size_t line,
                           const std::string& reason)
    : std::runtime_error(message(file, line, reason)), file_(file), line_(line), reason_(reason) {}

}  // namespace flockmap::plot
