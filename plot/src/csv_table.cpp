#include "flockmap/plot/csv_table.hpp"

#include <algorithm>
#include <charconv>
#include <fstream>
#include <limits>
#include <sstream>
#include <string_view>

#include "flockmap/plot/results_error.hpp"

namespace flockmap::plot {

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) {
    s.remove_suffix(1);
  }
  return s;
}

// Calls `field` with each comma-separated field of `line`, trimmed.
template <typename F>
void split(std::string_view line, F&& field) {
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    field(trim(line.substr(start, comma == std::string_view::npos ? comma : comma - start)));
    if (comma == std::string_view::npos) return;
    start = comma + 1;
  }
}

bool parse_number(std::string_view s, double& out) {
  if (s.empty()) return false;
  if (s.front() == '+') s.remove_prefix(1);  // from_chars takes no leading '+'
  const char* end = s.data() + s.size();
  const auto [ptr, ec] = std::from_chars(s.data(), end, out);
  if (ec == std::errc::result_out_of_range) {
    // a denormal or beyond the double range: read it the slow way rather than reject it
    out = std::strtod(std::string(s).c_str(), nullptr);
    return ptr == end;
  }
  return ec == std::errc() && ptr == end;
}

std::string shorten(std::string_view s) {
  return s.size() <= 40 ? std::string(s) : std::string(s.substr(0, 37)) + "...";
}

}  // namespace

CsvTable CsvTable::read(const std::filesystem::path& file,
                        const std::vector<std::string>& required) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ResultsError(file, 0, "cannot open (missing or unreadable)");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw ResultsError(file, 0, "read failed");
  const std::string text = buffer.str();

  CsvTable t;
  t.file_ = file;
  std::string_view rest(text);
  std::size_t line_no = 0;
  bool have_header = false;
  std::vector<int> slot;  // for each header column, its index in columns_ or -1
  std::vector<std::string_view> fields;
  while (!rest.empty()) {
    const std::size_t nl = rest.find('\n');
    const std::string_view line = trim(rest.substr(0, nl));
    rest = nl == std::string_view::npos ? std::string_view() : rest.substr(nl + 1);
    ++line_no;
    if (line.empty()) continue;
    fields.clear();
    split(line, [&](std::string_view f) { fields.push_back(f); });
    if (!have_header) {
      have_header = true;
      for (const auto& f : fields) t.names_.emplace_back(f);
      for (std::size_t i = 0; i < t.names_.size(); ++i) {
        if (t.names_[i].empty()) throw ResultsError(file, line_no, "empty column name in header");
        if (std::find(t.names_.begin(), t.names_.begin() + static_cast<long>(i), t.names_[i]) !=
            t.names_.begin() + static_cast<long>(i)) {
          throw ResultsError(file, line_no, "column '" + t.names_[i] + "' appears twice");
        }
      }
      slot.assign(t.names_.size(), -1);
      for (std::size_t r = 0; r < required.size(); ++r) {
        const auto it = std::find(t.names_.begin(), t.names_.end(), required[r]);
        if (it == t.names_.end()) {
          throw ResultsError(file, line_no, "header lacks column '" + required[r] + "'");
        }
        slot[static_cast<std::size_t>(it - t.names_.begin())] = static_cast<int>(r);
      }
      t.columns_.assign(required.size(), {});
      t.names_ = required;
      continue;
    }
    if (fields.size() != slot.size()) {
      throw ResultsError(file, line_no,
                         "expected " + std::to_string(slot.size()) + " fields, got " +
                             std::to_string(fields.size()));
    }
    for (std::size_t i = 0; i < fields.size(); ++i) {
      double v = 0.0;
      if (!parse_number(fields[i], v)) {
        throw ResultsError(
            file, line_no,
            "field " + std::to_string(i + 1) + " is not a number: '" + shorten(fields[i]) + "'");
      }
      if (slot[i] >= 0) t.columns_[static_cast<std::size_t>(slot[i])].push_back(v);
    }
    t.lines_.push_back(line_no);
  }
  if (!have_header) throw ResultsError(file, 0, "empty file (no header line)");
  return t;
}

const std::vector<double>& CsvTable::column(const std::string& name) const {
  const auto it = std::find(names_.begin(), names_.end(), name);
  if (it == names_.end()) {
    throw std::logic_error("CsvTable::column: '" + name + "' was not a required column");
  }
  return columns_[static_cast<std::size_t>(it - names_.begin())];
}

}  // namespace flockmap::plot
