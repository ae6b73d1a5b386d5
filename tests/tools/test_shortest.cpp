// The C example tool's number text (tools/cyclone_map_reader/shortest.c) is the monitor's:
// map.csv is written with fmt's "{}" (monitor/src/results.cpp), so both must give the same
// characters for every double, or a tool's CSV would differ from map.csv.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <string>

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include "shortest.h"

namespace {

std::string ours(double x) {
  char b[FLOCKMAP_NUMBER_CHARS];
  return flockmap_format_double(x, b);
}

// What map.csv holds for x (results.cpp, append_number).
std::string monitors(double x) { return std::isnan(x) ? "nan" : fmt::format("{}", x); }

}  // namespace

TEST_CASE("the tool writes what map.csv holds for chosen numbers") {
  CHECK(ours(0.0) == "0");
  CHECK(ours(-0.0) == "-0");
  CHECK(ours(1.0) == "1");
  CHECK(ours(-5.5) == "-5.5");
  CHECK(ours(100000.0) == "100000");
  CHECK(ours(1e15) == "1000000000000000");
  CHECK(ours(1e16) == "1e+16");
  CHECK(ours(0.0001) == "0.0001");
  CHECK(ours(0.00001) == "1e-05");
  CHECK(ours(1.5906538168063418e-09) == "1.5906538168063418e-09");
  CHECK(ours(0.1) == "0.1");
  CHECK(ours(5e-324) == "5e-324");
  CHECK(ours(std::numeric_limits<double>::max()) == "1.7976931348623157e+308");
  CHECK(ours(std::nan("")) == "nan");
  CHECK(ours(-std::nan("")) == "nan");
  CHECK(ours(std::numeric_limits<double>::infinity()) == "inf");
  CHECK(ours(-std::numeric_limits<double>::infinity()) == "-inf");
}

TEST_CASE("the tool writes what map.csv holds for every kind of double") {
  long differ = 0, checked = 0;
  auto same = [&](double x) {
    ++checked;
    if (ours(x) != monitors(x)) {
      if (++differ <= 5) FAIL_CHECK(fmt::format("{:a}: fmt {} ours {}", x, monitors(x), ours(x)));
    }
  };
  // Powers of two and their neighbours: where the rounding interval is lopsided.
  for (int k = -1074; k <= 1023; ++k) {
    const double p = std::ldexp(1.0, k);
    same(p);
    same(std::nextafter(p, 0.0));
    same(std::nextafter(p, 2 * p));
  }
  std::mt19937_64 g(12);
  for (int i = 0; i < 100000; ++i) {  // any bit pattern: every exponent, subnormals
    const std::uint64_t u = g();
    double x;
    std::memcpy(&x, &u, sizeof x);
    same(x);
  }
  // Numbers like a map's: cell centres, estimates of a field, confidences, near 10^k.
  std::uniform_real_distribution<double> field(-3.0, 3.0), confidence(0.0, 500.0);
  for (int i = 0; i < 50000; ++i) {
    same(field(g));
    same(confidence(g));
    same(-5.5 + (i % 23) * 0.5);
    same(std::pow(10.0, i % 40 - 20) * (1 + i % 7));
  }
  INFO(checked << " doubles compared");
  CHECK(differ == 0);
}
