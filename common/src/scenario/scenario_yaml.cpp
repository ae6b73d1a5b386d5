// Scenario files: reading, validating and writing the YAML format of scenarios/paper.yaml.

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <set>
#include <sstream>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "flockmap/scenario/scenario.hpp"

namespace flockmap::scenario {

namespace {

namespace fs = std::filesystem;
using Keys = std::initializer_list<std::string_view>;

constexpr std::string_view kUntilPathEnd = "until_path_end";

std::string join_key(const std::string& path, std::string_view key) {
  if (path.empty()) return std::string(key);
  return path + "." + std::string(key);
}

std::string index_key(const std::string& path, std::size_t i) {
  return fmt::format("{}[{}]", path, i);
}

/// Optimal string alignment distance (Levenshtein plus adjacent transpositions).
std::size_t edit_distance(std::string_view a, std::string_view b) {
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1, 0));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i) {
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[n][m];
}

bool is_string_scalar(const YAML::Node& node) {
  return node.IsScalar() && (node.Tag() == "!" || node.Tag() == "tag:yaml.org,2002:str");
}

/// How a node looks, for "expected X, got Y".
std::string describe(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "nothing";
  if (node.IsSequence()) return node.size() == 0 ? "an empty list" : "a list";
  if (node.IsMap()) return "a map";
  if (is_string_scalar(node)) return "the string '" + node.Scalar() + "'";
  return "'" + node.Scalar() + "'";
}

std::string to_lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  return out;
}

std::string_view strip_plus(std::string_view s) {
  if (s.size() > 1 && s[0] == '+' && s[1] != '+' && s[1] != '-') s.remove_prefix(1);
  return s;
}

enum class Parsed { ok, invalid, non_finite };

Parsed parse_double(std::string_view text, double& out) {
  const std::string_view s = strip_plus(text);
  std::string_view unsigned_part = s;
  if (!unsigned_part.empty() && unsigned_part[0] == '-') unsigned_part.remove_prefix(1);
  const std::string lower = to_lower(unsigned_part);
  if (lower == ".inf" || lower == "inf" || lower == "infinity" || lower == ".nan" ||
      lower == "nan") {
    return Parsed::non_finite;
  }
  if (s.empty()) return Parsed::invalid;
  double value = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (end != s.data() + s.size()) return Parsed::invalid;
  if (ec == std::errc::result_out_of_range) return Parsed::non_finite;
  if (ec != std::errc()) return Parsed::invalid;
  if (!std::isfinite(value)) return Parsed::non_finite;
  out = value;
  return Parsed::ok;
}

template <typename Int>
Parsed parse_integer(std::string_view text, Int& out) {
  const std::string_view s = strip_plus(text);
  if (s.empty()) return Parsed::invalid;
  Int value = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (end != s.data() + s.size()) return Parsed::invalid;
  if (ec == std::errc::result_out_of_range) return Parsed::non_finite;
  if (ec != std::errc()) return Parsed::invalid;
  out = value;
  return Parsed::ok;
}

/// Reads values out of a YAML tree, throwing ScenarioError with the dotted key on any defect.
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& reason) const {
    throw ScenarioError(source_, key, reason);
  }

  /// `node` must be a map whose keys are all in `known` (no duplicates) and include
  /// every key of `required`.
  void check_keys(const YAML::Node& node, const std::string& path, Keys known,
                  Keys required) const {
    if (!node.IsMap()) {
      fail(path,
           (path.empty() ? "expected a map of scenario settings, got " : "expected a map, got ") +
               describe(node));
    }
    std::set<std::string> seen;
    for (const auto& kv : node) {
      if (!kv.first.IsScalar()) fail(path, "expected plain keys, got " + describe(kv.first));
      const std::string& name = kv.first.Scalar();
      if (!seen.insert(name).second) fail(join_key(path, name), "duplicate key");
      if (std::find(known.begin(), known.end(), name) != known.end()) continue;
      std::string reason = "unknown key '" + name + "'";
      std::string_view best;
      std::size_t best_distance = 3;
      for (const std::string_view k : known) {
        const std::size_t dist = edit_distance(name, k);
        if (dist < best_distance && dist < name.size()) {
          best = k;
          best_distance = dist;
        }
      }
      if (!best.empty()) reason += " (did you mean '" + std::string(best) + "'?)";
      fail(join_key(path, name), reason);
    }
    for (const std::string_view k : required) {
      if (!node[std::string(k)]) fail(join_key(path, k), "missing key");
    }
  }

  std::string string(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar()) fail(key, "expected a string, got " + describe(node));
    return node.Scalar();
  }

  std::string nonempty_string(const YAML::Node& node, const std::string& key) const {
    std::string s = string(node, key);
    if (s.empty()) fail(key, "must not be empty");
    return s;
  }

  double number(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar() || is_string_scalar(node)) {
      fail(key, "expected a number, got " + describe(node));
    }
    double value = 0.0;
    switch (parse_double(node.Scalar(), value)) {
      case Parsed::ok:
        return value;
      case Parsed::non_finite:
        fail(key, "expected a finite number, got '" + node.Scalar() + "'");
      case Parsed::invalid:
        break;
    }
    fail(key, "expected a number, got '" + node.Scalar() + "'");
  }

  double positive(const YAML::Node& node, const std::string& key) const {
    const double v = number(node, key);
    if (!(v > 0.0)) fail(key, "must be positive, got " + node.Scalar());
    return v;
  }

  double non_negative(const YAML::Node& node, const std::string& key) const {
    const double v = number(node, key);
    if (v < 0.0) fail(key, "must not be negative, got " + node.Scalar());
    return v;
  }

  /// A number strictly between lo and hi.
  double open_interval(const YAML::Node& node, const std::string& key, double lo, double hi) const {
    const double v = number(node, key);
    if (!(v > lo && v < hi)) {
      fail(key, fmt::format("must be strictly between {} and {}, got {}", lo, hi, node.Scalar()));
    }
    return v;
  }

  /// A (signed) integer of at least `min`.
  std::int64_t integer(const YAML::Node& node, const std::string& key, std::int64_t min) const {
    if (!node.IsScalar() || is_string_scalar(node)) {
      fail(key, "expected an integer, got " + describe(node));
    }
    long long value = 0;
    switch (parse_integer(node.Scalar(), value)) {
      case Parsed::ok:
        break;
      case Parsed::non_finite:
        fail(key, "integer too large: '" + node.Scalar() + "'");
      case Parsed::invalid: {
        double d = 0.0;
        if (parse_double(node.Scalar(), d) != Parsed::invalid) {
          fail(key, "expected an integer, got the non-integer '" + node.Scalar() + "'");
        }
        fail(key, "expected an integer, got '" + node.Scalar() + "'");
      }
    }
    if (value < min) fail(key, fmt::format("must be at least {}, got {}", min, value));
    return static_cast<std::int64_t>(value);
  }

  int small_integer(const YAML::Node& node, const std::string& key, int min) const {
    const std::int64_t v = integer(node, key, min);
    if (v > std::numeric_limits<int>::max()) {
      fail(key, fmt::format("must be at most {}, got {}", std::numeric_limits<int>::max(), v));
    }
    return static_cast<int>(v);
  }

  std::uint64_t unsigned_integer(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar() || is_string_scalar(node)) {
      fail(key, "expected a non-negative integer, got " + describe(node));
    }
    const std::string& text = node.Scalar();
    unsigned long long value = 0;
    switch (parse_integer(text, value)) {
      case Parsed::ok:
        return static_cast<std::uint64_t>(value);
      case Parsed::non_finite:
        fail(key, "integer too large: '" + text + "' (at most 18446744073709551615)");
      case Parsed::invalid:
        break;
    }
    long long signed_value = 0;
    if (parse_integer(text, signed_value) != Parsed::invalid) {
      fail(key, "must not be negative, got " + text);
    }
    double d = 0.0;
    if (parse_double(text, d) != Parsed::invalid) {
      fail(key, "expected a non-negative integer, got the non-integer '" + text + "'");
    }
    fail(key, "expected a non-negative integer, got '" + text + "'");
  }

  /// A list of exactly two numbers, [first, second].
  std::pair<double, double> pair(const YAML::Node& node, const std::string& key,
                                 std::string_view shape) const {
    if (!node.IsSequence()) {
      fail(key, fmt::format("expected {}, got {}", shape, describe(node)));
    }
    if (node.size() != 2) {
      fail(key, fmt::format("expected {}, got a list of {} values", shape, node.size()));
    }
    return {number(node[0], index_key(key, 0)), number(node[1], index_key(key, 1))};
  }

  /// [min, max] with max > min (strict) or max >= min.
  std::pair<double, double> range(const YAML::Node& node, const std::string& key,
                                  bool strict) const {
    const auto r = pair(node, key, "[min, max]");
    if (strict ? !(r.second > r.first) : r.second < r.first) {
      fail(key, fmt::format("max ({}) must be {} min ({})", node[1].Scalar(),
                            strict ? "greater than" : "at least", node[0].Scalar()));
    }
    return r;
  }

  core::Vec2 point(const YAML::Node& node, const std::string& key) const {
    const auto p = pair(node, key, "a point [x, y]");
    return core::Vec2(p.first, p.second);
  }

  /// The node must be a list.
  void expect_list(const YAML::Node& node, const std::string& key, std::string_view of) const {
    if (!node.IsSequence())
      fail(key, fmt::format("expected a list of {}, got {}", of, describe(node)));
  }

 private:
  std::string source_;
};

core::Gaussian read_gaussian(const Reader& r, const YAML::Node& node, const std::string& key) {
  r.check_keys(node, key, {"theta", "mean", "cov"}, {"theta", "mean", "cov"});
  core::Gaussian g;
  g.theta = r.number(node["theta"], join_key(key, "theta"));
  g.mean = r.point(node["mean"], join_key(key, "mean"));

  const std::string cov_key = join_key(key, "cov");
  const YAML::Node cov = node["cov"];
  constexpr std::string_view kShape = "a 2 x 2 matrix [[a, b], [b, d]]";
  if (!cov.IsSequence() || cov.size() != 2) {
    r.fail(cov_key, fmt::format("expected {}, got {}", kShape,
                                cov.IsSequence() ? fmt::format("a list of {} entries", cov.size())
                                                 : describe(cov)));
  }
  for (std::size_t i = 0; i < 2; ++i) {
    const YAML::Node row = cov[i];
    if (!row.IsSequence() || row.size() != 2) {
      r.fail(index_key(cov_key, i),
             fmt::format("expected a row of 2 numbers of {}, got {}", kShape,
                         row.IsSequence() ? fmt::format("a list of {} values", row.size())
                                          : describe(row)));
    }
    for (std::size_t j = 0; j < 2; ++j) {
      g.cov(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) =
          r.number(row[j], index_key(index_key(cov_key, i), j));
    }
  }

  const double a = g.cov(0, 0), b = g.cov(0, 1), c = g.cov(1, 0), d = g.cov(1, 1);
  const double scale = std::max({std::abs(a), std::abs(b), std::abs(c), std::abs(d)});
  if (std::abs(b - c) > 1e-12 * scale) {
    r.fail(cov_key, fmt::format("covariance must be symmetric, got {} and {} off the diagonal",
                                cov[0][1].Scalar(), cov[1][0].Scalar()));
  }
  const double off = b + (c - b) / 2.0;  // b itself when b == c
  const double det = a * d - off * off;
  if (!(a > 0.0) || !(d > 0.0) || !(det > 0.0)) {
    r.fail(cov_key, fmt::format("covariance must be positive definite (diagonal {} and {}, "
                                "determinant {})",
                                a, d, det));
  }
  g.cov(0, 1) = off;
  g.cov(1, 0) = off;
  return g;
}

void read_field(const Reader& r, const YAML::Node& node, Scenario& s) {
  r.check_keys(node, "field", {"gaussians", "file"}, {});
  const YAML::Node gaussians = node["gaussians"];
  const YAML::Node file = node["file"];
  if (gaussians && file) r.fail("field", "give either gaussians or file, not both");
  if (!gaussians && !file) r.fail("field.gaussians", "missing key (or give field.file)");
  if (file) {
    s.field.file = r.nonempty_string(file, "field.file");
    return;
  }
  r.expect_list(gaussians, "field.gaussians", "Gaussians {theta, mean, cov}");
  if (gaussians.size() == 0) r.fail("field.gaussians", "must list at least one Gaussian");
  for (std::size_t i = 0; i < gaussians.size(); ++i) {
    s.field.gaussians.push_back(read_gaussian(r, gaussians[i], index_key("field.gaussians", i)));
  }
}

void read_grid(const Reader& r, const YAML::Node& node, Scenario& s) {
  r.check_keys(node, "grid", {"x", "y", "spacing"}, {"x", "y", "spacing"});
  const auto x = r.range(node["x"], "grid.x", true);
  const auto y = r.range(node["y"], "grid.y", true);
  s.grid.x_min = x.first;
  s.grid.x_max = x.second;
  s.grid.y_min = y.first;
  s.grid.y_max = y.second;
  s.grid.spacing = r.positive(node["spacing"], "grid.spacing");
  s.make_grid();  // whole multiples of the spacing; throws ScenarioError on key "grid"
}

void read_agents(const Reader& r, const YAML::Node& node, Scenario& s) {
  r.check_keys(
      node, "agents",
      {"count", "capacity", "informed", "start_region", "positions", "sensing_range",
       "comm_range", "sense_every", "estimate_every", "max_speed"},
      {"count", "informed", "sensing_range", "comm_range", "sense_every", "estimate_every"});
  auto& a = s.agents;
  a.count = r.small_integer(node["count"], "agents.count", 1);
  const auto n = static_cast<std::size_t>(a.count);
  a.capacity = node["capacity"] ? r.small_integer(node["capacity"], "agents.capacity", 1) : a.count;
  if (a.capacity < a.count) {
    r.fail("agents.capacity",
           fmt::format("{} is fewer than agents.count = {}", a.capacity, a.count));
  }

  a.informed = r.small_integer(node["informed"], "agents.informed", 0);
  if (a.informed > a.count) {
    r.fail("agents.informed", fmt::format("{} informed agents but only {} agent{}", a.informed,
                                          a.count, a.count == 1 ? "" : "s"));
  }

  const YAML::Node region = node["start_region"];
  const YAML::Node positions = node["positions"];
  if (region && positions) r.fail("agents", "give either start_region or positions, not both");
  if (!region && !positions) {
    r.fail("agents.start_region", "missing key (or give agents.positions)");
  }
  if (region) {
    r.check_keys(region, "agents.start_region", {"x", "y"}, {"x", "y"});
    const auto x = r.range(region["x"], "agents.start_region.x", false);
    const auto y = r.range(region["y"], "agents.start_region.y", false);
    a.start_x_min = x.first;
    a.start_x_max = x.second;
    a.start_y_min = y.first;
    a.start_y_max = y.second;
  } else {
    r.expect_list(positions, "agents.positions", "points [x, y]");
    if (positions.size() != n) {
      r.fail("agents.positions",
             fmt::format("expected {} positions (one per agent), got {}", n, positions.size()));
    }
    for (std::size_t i = 0; i < n; ++i) {
      a.positions.push_back(r.point(positions[i], index_key("agents.positions", i)));
    }
  }

  const YAML::Node range = node["sensing_range"];
  if (range.IsSequence()) {
    if (range.size() != n) {
      r.fail("agents.sensing_range",
             fmt::format("expected one sensing range per agent ({}), got {}", n, range.size()));
    }
    for (std::size_t i = 0; i < n; ++i) {
      a.sensing_range.push_back(r.positive(range[i], index_key("agents.sensing_range", i)));
    }
  } else if (range.IsMap()) {
    r.fail("agents.sensing_range",
           fmt::format("expected a number or a list of {} numbers, got a map", n));
  } else {
    a.sensing_range.assign(n, r.positive(range, "agents.sensing_range"));
  }

  a.comm_range = r.positive(node["comm_range"], "agents.comm_range");
  a.sense_every = r.small_integer(node["sense_every"], "agents.sense_every", 1);
  a.estimate_every = r.small_integer(node["estimate_every"], "agents.estimate_every", 1);
  if (node["max_speed"]) a.max_speed = r.positive(node["max_speed"], "agents.max_speed");
}

void read_consensus(const Reader& r, const YAML::Node& node, Scenario& s) {
  r.check_keys(node, "consensus", {"weights", "f_w1", "f_w2", "iterations"},
               {"weights", "f_w1", "f_w2", "iterations"});
  const std::string weights = r.string(node["weights"], "consensus.weights");
  if (!core::parse_weight_design(weights, s.consensus.design)) {
    r.fail("consensus.weights", "expected ratio, wd1 or wd2, got '" + weights + "'");
  }
  s.consensus.f_w1 = r.open_interval(node["f_w1"], "consensus.f_w1", 0.0, 1.0);
  s.consensus.f_w2 = r.open_interval(node["f_w2"], "consensus.f_w2", 0.0, 1.0);
  s.consensus_iterations = r.small_integer(node["iterations"], "consensus.iterations", 1);
}

void read_flocking(const Reader& r, const YAML::Node& node, Scenario& s) {
  r.check_keys(node, "flocking",
               {"epsilon", "h", "a", "b", "k_c", "c1_alpha", "c2_alpha", "c1_t", "c2_t", "k1", "k2",
                "k3", "k4", "k_dam"},
               {"epsilon", "h", "a", "b", "k_c", "c1_alpha", "c2_alpha", "c1_t", "c2_t", "k1", "k2",
                "k3", "k4", "k_dam"});
  auto& f = s.flocking;
  f.epsilon = r.open_interval(node["epsilon"], "flocking.epsilon", 0.0, 1.0);
  f.h = r.open_interval(node["h"], "flocking.h", 0.0, 1.0);
  f.phi_a = r.positive(node["a"], "flocking.a");
  f.phi_b = r.positive(node["b"], "flocking.b");
  if (f.phi_a > f.phi_b) {
    r.fail("flocking.a", fmt::format("a ({}) must not exceed b ({}): need 0 < a <= b",
                                     node["a"].Scalar(), node["b"].Scalar()));
  }
  s.k_c = r.positive(node["k_c"], "flocking.k_c");
  f.c1_alpha = r.non_negative(node["c1_alpha"], "flocking.c1_alpha");
  f.c2_alpha = r.non_negative(node["c2_alpha"], "flocking.c2_alpha");
  f.c1_t = r.non_negative(node["c1_t"], "flocking.c1_t");
  f.c2_t = r.non_negative(node["c2_t"], "flocking.c2_t");
  f.k1 = r.open_interval(node["k1"], "flocking.k1", 0.9, 1.0);
  f.k2 = r.positive(node["k2"], "flocking.k2");
  f.k3 = r.positive(node["k3"], "flocking.k3");
  f.k4 = r.open_interval(node["k4"], "flocking.k4", 0.0, 1.0);
  f.k_dam = r.positive(node["k_dam"], "flocking.k_dam");
}

void read_time(const Reader& r, const YAML::Node& node, Scenario& s) {
  r.check_keys(node, "time", {"dt", "steps"}, {"dt", "steps"});
  s.dt = r.positive(node["dt"], "time.dt");
  const YAML::Node steps = node["steps"];
  if (steps.IsScalar() && steps.Scalar() == kUntilPathEnd) {
    s.steps.reset();
    return;
  }
  double ignored = 0.0;
  if (!steps.IsScalar() || is_string_scalar(steps) ||
      parse_double(steps.Scalar(), ignored) == Parsed::invalid) {
    r.fail("time.steps", "expected a number of steps or until_path_end, got " + describe(steps));
  }
  s.steps = r.integer(steps, "time.steps", 1);
}

// ---- writing ----

std::string num(double v) { return fmt::format("{}", v); }

std::string pair_text(double a, double b) { return "[" + num(a) + ", " + num(b) + "]"; }

/// A YAML double-quoted string.
std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    switch (ch) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (c < 0x20 || c == 0x7f) {
          out += fmt::format("\\x{:02x}", static_cast<unsigned>(c));
        } else {
          out += ch;
        }
    }
  }
  return out + "\"";
}

std::string one_line(std::string s) {
  std::replace(s.begin(), s.end(), '\n', ' ');
  std::replace(s.begin(), s.end(), '\r', ' ');
  return s;
}

}  // namespace

Scenario parse_scenario(const std::string& yaml_text, const std::string& source) {
  const YAML::Node root = [&] {
    try {
      return YAML::Load(yaml_text);
    } catch (const YAML::ParserException& e) {
      throw ScenarioError(source, "",
                          fmt::format("YAML syntax error at line {}, column {}: {}",
                                      e.mark.line + 1, e.mark.column + 1, e.msg));
    }
  }();

  const Reader r(source);
  Scenario s;
  s.source = source;
  try {
    r.check_keys(root, "",
                 {"name", "description", "seed", "field", "grid", "agents", "sensing", "consensus",
                  "temporal", "flocking", "leader", "time"},
                 {"name", "seed", "field", "grid", "agents", "sensing", "consensus", "temporal",
                  "flocking", "leader", "time"});
    s.name = r.nonempty_string(root["name"], "name");
    const YAML::Node description = root["description"];
    if (description && !description.IsNull()) s.description = r.string(description, "description");
    s.seed = r.unsigned_integer(root["seed"], "seed");

    read_field(r, root["field"], s);
    read_grid(r, root["grid"], s);
    read_agents(r, root["agents"], s);

    const YAML::Node sensing = root["sensing"];
    r.check_keys(sensing, "sensing", {"c_v"}, {"c_v"});
    s.consensus.c_v = r.open_interval(sensing["c_v"], "sensing.c_v", 0.0, 1.0);

    read_consensus(r, root["consensus"], s);

    const std::string temporal = r.string(root["temporal"], "temporal");
    if (!core::parse_temporal_mode(temporal, s.temporal)) {
      r.fail("temporal", "expected weighted or average, got '" + temporal + "'");
    }

    read_flocking(r, root["flocking"], s);

    const YAML::Node leader = root["leader"];
    r.check_keys(leader, "leader", {"speed", "hold_steps"}, {"speed", "hold_steps"});
    s.leader.speed = r.positive(leader["speed"], "leader.speed");
    s.leader.hold_steps = r.integer(leader["hold_steps"], "leader.hold_steps", 0);
    if (s.agents.max_speed == 0.0) s.agents.max_speed = 4.0 * s.leader.speed;

    read_time(r, root["time"], s);
  } catch (const YAML::Exception& e) {
    // Should not happen (every access above is checked), but never let one escape untranslated.
    throw ScenarioError(source, "", std::string("cannot read the scenario: ") + e.what());
  }

  s.flocking.r = s.agents.comm_range;
  s.flocking.d = s.agents.comm_range / s.k_c;
  return s;
}

Scenario load_scenario(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw ScenarioError(path, "", "no such scenario file");
  if (fs::is_directory(path, ec)) {
    throw ScenarioError(path, "", "is a directory, not a scenario file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError(path, "", "cannot open the scenario file for reading");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ScenarioError(path, "", "cannot read the scenario file");

  Scenario s = parse_scenario(text.str(), path);
  if (!s.field.file.empty()) {
    fs::path file(s.field.file);
    if (file.is_relative()) file = fs::absolute(fs::path(path), ec).parent_path() / file;
    file = file.lexically_normal();
    s.field.file = file.string();
    if (!fs::is_regular_file(file, ec)) {
      throw ScenarioError(path, "field.file", "no such file: " + s.field.file);
    }
  }
  return s;
}

Scenario builtin_paper_scenario() {
  return parse_scenario(builtin_paper_yaml(), "<built-in paper>");
}

void apply_overrides(Scenario& s, const Overrides& o) {
  if (o.agents) {
    const int n = *o.agents;
    if (n < 1)
      throw ScenarioError(s.source, "--agents", fmt::format("must be at least 1, got {}", n));
    if (!s.agents.positions.empty() && s.agents.positions.size() != static_cast<std::size_t>(n)) {
      throw ScenarioError(s.source, "--agents",
                          fmt::format("--agents {} conflicts with the {} explicit positions in "
                                      "agents.positions (use a start_region, or list {} "
                                      "positions)",
                                      n, s.agents.positions.size(), n));
    }
    if (s.agents.informed > n) {
      throw ScenarioError(
          s.source, "--agents",
          fmt::format("--agents {} is fewer than agents.informed = {}", n, s.agents.informed));
    }
    auto& ranges = s.agents.sensing_range;
    const bool uniform = !ranges.empty() && std::all_of(ranges.begin(), ranges.end(),
                                                        [&](double v) { return v == ranges[0]; });
    if (uniform) {
      ranges.assign(static_cast<std::size_t>(n), ranges[0]);
    } else if (ranges.size() != static_cast<std::size_t>(n)) {
      throw ScenarioError(s.source, "--agents",
                          fmt::format("--agents {} conflicts with the {} per-agent values in "
                                      "agents.sensing_range",
                                      n, ranges.size()));
    }
    if (s.agents.positions.empty() && n != s.agents.count) {
      // Keep the file's start density: scale the region's area by n / count about its top
      // edge's centre, so a larger swarm still starts below where the region's top was.
      const double f = std::sqrt(static_cast<double>(n) / s.agents.count);
      const double cx = 0.5 * (s.agents.start_x_min + s.agents.start_x_max);
      const double half = 0.5 * f * (s.agents.start_x_max - s.agents.start_x_min);
      s.agents.start_x_min = cx - half;
      s.agents.start_x_max = cx + half;
      s.agents.start_y_min =
          s.agents.start_y_max - f * (s.agents.start_y_max - s.agents.start_y_min);
    }
    // Spare ids for joining agents stay spare.
    s.agents.capacity = n + std::max(0, s.agents.capacity - s.agents.count);
    s.agents.count = n;
  }
  if (o.seed) s.seed = *o.seed;
  if (o.weights) s.consensus.design = *o.weights;
  if (o.temporal) s.temporal = *o.temporal;
}

std::string to_yaml(const Scenario& s) {
  std::string out;
  auto line = [&out](const std::string& text) {
    out += text;
    out += '\n';
  };
  line("# flockmap scenario, resolved from " + one_line(s.source));
  line("name: " + quoted(s.name));
  line("description: " + quoted(s.description));
  line(fmt::format("seed: {}", s.seed));
  line("");
  line("field:");
  if (!s.field.file.empty()) {
    line("  file: " + quoted(s.field.file));
  } else {
    line("  gaussians:");
    for (const auto& g : s.field.gaussians) {
      line(fmt::format("    - {{theta: {}, mean: {}, cov: [{}, {}]}}", num(g.theta),
                       pair_text(g.mean.x(), g.mean.y()), pair_text(g.cov(0, 0), g.cov(0, 1)),
                       pair_text(g.cov(1, 0), g.cov(1, 1))));
    }
  }
  line("");
  line("grid:");
  line("  x: " + pair_text(s.grid.x_min, s.grid.x_max));
  line("  y: " + pair_text(s.grid.y_min, s.grid.y_max));
  line("  spacing: " + num(s.grid.spacing));
  line("");
  const auto& a = s.agents;
  line("agents:");
  line(fmt::format("  count: {}", a.count));
  line(fmt::format("  capacity: {}", a.capacity));
  line(fmt::format("  informed: {}", a.informed));
  if (!a.positions.empty()) {
    line("  positions:");
    for (const auto& q : a.positions) line("    - " + pair_text(q.x(), q.y()));
  } else {
    line("  start_region: {x: " + pair_text(a.start_x_min, a.start_x_max) +
         ", y: " + pair_text(a.start_y_min, a.start_y_max) + "}");
  }
  const bool uniform =
      !a.sensing_range.empty() && std::all_of(a.sensing_range.begin(), a.sensing_range.end(),
                                              [&](double v) { return v == a.sensing_range[0]; });
  if (uniform) {
    line("  sensing_range: " + num(a.sensing_range[0]));
  } else {
    std::string list;
    for (const double v : a.sensing_range) list += (list.empty() ? "" : ", ") + num(v);
    line("  sensing_range: [" + list + "]");
  }
  line("  comm_range: " + num(a.comm_range));
  line(fmt::format("  sense_every: {}", a.sense_every));
  line(fmt::format("  estimate_every: {}", a.estimate_every));
  line("  max_speed: " + num(a.max_speed));
  line("");
  line("sensing:");
  line("  c_v: " + num(s.consensus.c_v));
  line("");
  line("consensus:");
  line("  weights: " + std::string(core::to_string(s.consensus.design)));
  line("  f_w1: " + num(s.consensus.f_w1));
  line("  f_w2: " + num(s.consensus.f_w2));
  line(fmt::format("  iterations: {}", s.consensus_iterations));
  line("");
  line("temporal: " + std::string(core::to_string(s.temporal)));
  line("");
  const auto& f = s.flocking;
  line("flocking:");
  line("  epsilon: " + num(f.epsilon));
  line("  h: " + num(f.h));
  line("  a: " + num(f.phi_a));
  line("  b: " + num(f.phi_b));
  line("  k_c: " + num(s.k_c));
  line("  c1_alpha: " + num(f.c1_alpha));
  line("  c2_alpha: " + num(f.c2_alpha));
  line("  c1_t: " + num(f.c1_t));
  line("  c2_t: " + num(f.c2_t));
  line("  k1: " + num(f.k1));
  line("  k2: " + num(f.k2));
  line("  k3: " + num(f.k3));
  line("  k4: " + num(f.k4));
  line("  k_dam: " + num(f.k_dam));
  line("");
  line("leader:");
  line("  speed: " + num(s.leader.speed));
  line(fmt::format("  hold_steps: {}", s.leader.hold_steps));
  line("");
  line("time:");
  line("  dt: " + num(s.dt));
  line("  steps: " + (s.steps ? fmt::format("{}", *s.steps) : std::string(kUntilPathEnd)));
  return out;
}

namespace {
// The lines of a to_yaml() text, each with the dotted path of its key ("agents.count").
std::vector<std::pair<std::string, std::string>> keyed_lines(const std::string& text) {
  std::vector<std::pair<std::string, std::string>> out;
  std::vector<std::pair<std::size_t, std::string>> parents;  // (indent, key)
  std::size_t pos = 0;
  while (pos <= text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(pos, end - pos);
    pos = end + 1;
    const std::size_t indent = line.find_first_not_of(' ');
    if (indent == std::string::npos || line[indent] == '#') continue;
    while (!parents.empty() && parents.back().first >= indent) parents.pop_back();
    std::string path;
    for (const auto& p : parents) path += p.second + ".";
    const std::size_t colon = line.find(':', indent);
    const bool item = line[indent] == '-';
    const std::string key = item || colon == std::string::npos
                                ? std::string("[item]")
                                : line.substr(indent, colon - indent);
    out.emplace_back(path + key, line.substr(indent));
    if (!item && colon != std::string::npos && line.find_first_not_of(' ', colon + 1) == std::string::npos) {
      parents.emplace_back(indent, key);
    }
  }
  return out;
}
}  // namespace

std::string first_difference(const std::string& here, const std::string& there) {
  if (here == there) return "";
  const auto a = keyed_lines(here);
  const auto b = keyed_lines(there);
  const std::size_t n = std::min(a.size(), b.size());
  for (std::size_t i = 0; i < n; ++i) {
    if (a[i] != b[i]) {
      return a[i].first + ": '" + a[i].second + "' here, '" + b[i].second + "' there" +
             (a[i].first != b[i].first ? " (key " + b[i].first + ")" : std::string());
    }
  }
  if (a.size() != b.size()) {
    const auto& longer = a.size() > b.size() ? a : b;
    return longer[n].first + ": only " + (a.size() > b.size() ? "here" : "there");
  }
  return "";  // they differ in comments (where each was resolved from) only
}

}  // namespace flockmap::scenario
