// The field, the grid, the measurement model and the random numbers (ALGORITHMS.md sections
// 1 and 2).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <unistd.h>  // getpid, for a temporary file name no parallel run shares

#include <catch2/catch.hpp>

#include "flockmap/core/field.hpp"
#include "flockmap/core/grid.hpp"
#include "flockmap/core/measurement.hpp"
#include "flockmap/core/random.hpp"

namespace {

using Catch::Matchers::Contains;
using flockmap::core::CellId;
using flockmap::core::Gaussian;
using flockmap::core::GaussianMixtureField;
using flockmap::core::Grid;
using flockmap::core::LatticeField;
using flockmap::core::Measurement;
using flockmap::core::Rng;
using flockmap::core::Vec2;

constexpr double kPi = 3.14159265358979323846;

Grid paper_grid() { return Grid(-5.5, 5.5, -5.0, 5.0, 0.5); }

/// Every cell whose centre x_min + ix s, y_min + iy s is within r of q, by scanning them all.
std::vector<CellId> brute_cells_within(const Grid& g, const Vec2& q, double r) {
  std::vector<CellId> out;
  for (int iy = 0; iy < g.ny(); ++iy) {
    for (int ix = 0; ix < g.nx(); ++ix) {
      const double dx = g.x_min() + ix * g.spacing() - q.x();
      const double dy = g.y_min() + iy * g.spacing() - q.y();
      if (dx * dx + dy * dy <= r * r) out.push_back(iy * g.nx() + ix);
    }
  }
  return out;
}

/// theta exp(-1/2 e^T C^-1 e) / (2 pi sqrt(det C)), with the 2 x 2 inverse written out.
double gaussian_by_hand(double theta, double mx, double my, double sxx, double sxy, double syy,
                        double x, double y) {
  const double det = sxx * syy - sxy * sxy;
  const double ex = x - mx, ey = y - my;
  const double quad = (syy * ex * ex - 2.0 * sxy * ex * ey + sxx * ey * ey) / det;
  return theta * std::exp(-0.5 * quad) / (2.0 * kPi * std::sqrt(det));
}

/// A file in the system's temporary directory, removed when the test ends.
class TempFile {
 public:
  TempFile(const std::string& name, const std::string& text)
      : path_(std::filesystem::temp_directory_path() /
              ("flockmap_test_field_grid_" + std::to_string(::getpid()) + "_" + name)) {
    std::ofstream(path_) << text;
  }
  ~TempFile() {
    std::error_code ec;
    std::filesystem::remove(path_, ec);
  }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  std::string path() const { return path_.string(); }

 private:
  std::filesystem::path path_;
};

/// The message of the runtime_error read_lattice_field_csv throws for `text`, or "" if none.
std::string read_error(const std::string& name, const std::string& text) {
  const TempFile f(name, text);
  try {
    (void)flockmap::core::read_lattice_field_csv(f.path());
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    // Every message starts with the file's path.
    CHECK(msg.rfind(f.path() + ":", 0) == 0);
    return msg.substr(f.path().size());
  }
  return "";
}

}  // namespace

TEST_CASE("The paper's grid has 23 x 21 = 483 cells", "[grid]") {
  const Grid g = paper_grid();
  CHECK(g.nx() == 23);
  CHECK(g.ny() == 21);
  CHECK(g.size() == 483);
  CHECK(g.x_max() == 5.5);
  CHECK(g.y_max() == 5.0);
  CHECK(g.centre(0) == Vec2(-5.5, -5.0));
  CHECK(g.centre(22) == Vec2(5.5, -5.0));
  CHECK(g.centre(23) == Vec2(-5.5, -4.5));  // row-major: k = iy * nx + ix
  CHECK(g.centre(482) == Vec2(5.5, 5.0));
  CHECK(g.contains(482));
  CHECK_FALSE(g.contains(483));
  CHECK_FALSE(g.contains(-1));
  CHECK_THROWS_AS(Grid(0.0, 1.0, 0.0, 1.0, 0.3), std::invalid_argument);
  CHECK_THROWS_AS(Grid(1.0, 0.0, 0.0, 1.0, 0.5), std::invalid_argument);
  CHECK_THROWS_AS(Grid(0.0, 1.0, 0.0, 1.0, 0.0), std::invalid_argument);
}

TEST_CASE("cells_within matches a brute-force scan", "[grid]") {
  const Grid g = paper_grid();
  std::vector<CellId> got;

  // By hand: at a cell centre, radius 0 gives that cell; radius 0.5 (exact in binary) adds its
  // four lattice neighbours; at a corner, radius 0.5 gives three cells.
  g.cells_within(Vec2(0.0, 0.0), 0.0, got);
  CHECK(got == std::vector<CellId>{10 * 23 + 11});
  g.cells_within(Vec2(0.0, 0.0), 0.5, got);
  CHECK(got ==
        std::vector<CellId>{9 * 23 + 11, 10 * 23 + 10, 10 * 23 + 11, 10 * 23 + 12, 11 * 23 + 11});
  g.cells_within(Vec2(-5.5, -5.0), 0.5, got);
  CHECK(got == std::vector<CellId>{0, 1, 23});
  g.cells_within(Vec2(20.0, 0.0), 3.0, got);  // far outside
  CHECK(got.empty());
  g.cells_within(Vec2(0.0, 0.0), 100.0, got);  // everything
  CHECK(got.size() == 483);

  Rng rng(42);
  int nonempty = 0, outside = 0;
  for (int n = 0; n < 3000; ++n) {
    const Vec2 q(rng.uniform(-9.0, 9.0), rng.uniform(-8.5, 8.5));
    const double r = n % 10 == 0 ? rng.uniform(0.0, 0.3) : rng.uniform(0.0, 4.0);
    g.cells_within(q, r, got);
    const std::vector<CellId> expected = brute_cells_within(g, q, r);
    INFO("q = (" << q.x() << ", " << q.y() << "), r = " << r);
    REQUIRE(got == expected);
    nonempty += expected.empty() ? 0 : 1;
    outside += (std::abs(q.x()) > 5.5 || std::abs(q.y()) > 5.0) ? 1 : 0;
  }
  CHECK(nonempty > 1000);
  CHECK(outside > 500);
}

TEST_CASE("A Gaussian mixture's value by hand", "[field]") {
  // One term: theta 2, mean (1, 2), C = diag(4, 1), at (3, 2): e^T C^-1 e = 4 / 4 = 1,
  // det C = 4, so F = 2 exp(-1/2) / (2 pi * 2) = exp(-1/2) / (2 pi).
  Eigen::Matrix2d c1;
  c1 << 4.0, 0.0, 0.0, 1.0;
  const GaussianMixtureField one({{2.0, Vec2(1.0, 2.0), c1}});
  CHECK(one.at(Vec2(3.0, 2.0)) == Approx(std::exp(-0.5) / (2.0 * kPi)).epsilon(1e-14));

  // Correlated: C = [[2, 1], [1, 2]], det 3, C^-1 = [[2, -1], [-1, 2]] / 3; at e = (1, 1):
  // e^T C^-1 e = 2 / 3, so theta exp(-1/3) / (2 pi sqrt 3). Two terms add.
  Eigen::Matrix2d c2;
  c2 << 2.0, 1.0, 1.0, 2.0;
  const GaussianMixtureField two({{2.0, Vec2(1.0, 2.0), c1}, {3.0, Vec2(2.0, 1.0), c2}});
  const double expected =
      std::exp(-0.5) / (2.0 * kPi) + 3.0 * std::exp(-1.0 / 3.0) / (2.0 * kPi * std::sqrt(3.0));
  CHECK(two.at(Vec2(3.0, 2.0)) == Approx(expected).epsilon(1e-14));

  // The paper's field, term by term with the written-out inverse.
  const GaussianMixtureField paper(flockmap::core::paper_field_terms());
  REQUIRE(paper.terms().size() == 4);
  for (const Vec2& z : {Vec2(1.0, 0.5), Vec2(2.0, 2.0), Vec2(-3.0, 4.0), Vec2(3.0, -3.0)}) {
    const double f = gaussian_by_hand(20.0, 2.0, 2.0, 2.25, 0.2999, 2.25, z.x(), z.y()) +
                     gaussian_by_hand(50.0, 1.0, 0.5, 1.25, 0.1666, 1.25, z.x(), z.y()) +
                     gaussian_by_hand(35.0, 4.3, 3.5, 1.25, 0.1666, 1.25, z.x(), z.y()) +
                     gaussian_by_hand(40.0, 3.0, -3.0, 1.25, 0.1666, 1.25, z.x(), z.y());
    CHECK(paper.at(z) == Approx(f).epsilon(1e-13));
  }

  Eigen::Matrix2d bad;
  bad << 1.0, 2.0, 2.0, 1.0;  // det -3
  CHECK_THROWS_AS(GaussianMixtureField({{1.0, Vec2::Zero(), bad}}), std::invalid_argument);
}

TEST_CASE("Measurement variance (5) and measure()", "[measurement]") {
  // (0.25 + 0.01) / 1.6^2 = 0.26 / 2.56 = 0.1015625
  CHECK(flockmap::core::measurement_variance(0.25, 0.01, 1.6) == Approx(0.1015625).epsilon(1e-15));
  CHECK(flockmap::core::measurement_variance(0.0, 0.01, 1.0) == Approx(0.01).epsilon(1e-15));

  const Grid g = paper_grid();
  const std::vector<double> truth =
      g.sample(GaussianMixtureField(flockmap::core::paper_field_terms()));
  const Vec2 q(0.3, -0.2);
  const double r_s = 1.6, c_v = 0.01;

  Rng a(flockmap::core::derive_seed(5, 3)), b(flockmap::core::derive_seed(5, 3));
  Rng other(flockmap::core::derive_seed(5, 4));
  const std::vector<Measurement> ma = flockmap::core::measure(g, truth, q, r_s, c_v, a);
  const std::vector<Measurement> mb = flockmap::core::measure(g, truth, q, r_s, c_v, b);
  const std::vector<Measurement> mo = flockmap::core::measure(g, truth, q, r_s, c_v, other);

  // The observed cells are those within r_s, in increasing id, with V from (5).
  std::vector<CellId> cells;
  g.cells_within(q, r_s, cells);
  REQUIRE(ma.size() == cells.size());
  REQUIRE(!ma.empty());
  for (std::size_t i = 0; i < ma.size(); ++i) {
    CHECK(ma[i].cell == cells[i]);
    const Vec2 c = g.centre(ma[i].cell);
    CHECK(ma[i].variance == Approx(((c - q).squaredNorm() + c_v) / (r_s * r_s)).epsilon(1e-14));
    // deterministic per seed: the same seed gives the same numbers, bit for bit
    CHECK(ma[i].value == mb[i].value);
    CHECK(ma[i].variance == mb[i].variance);
  }
  int differ = 0;
  for (std::size_t i = 0; i < ma.size(); ++i) differ += ma[i].value != mo[i].value ? 1 : 0;
  CHECK(differ == static_cast<int>(ma.size()));

  // (m - F) / sqrt(V) is standard normal: its empirical variance over ~90000 draws is 1 within
  // a few percent (standard error sqrt(2 / n) = 0.5 %).
  Rng rng(flockmap::core::derive_seed(11, 0));
  double sum = 0.0, sum2 = 0.0;
  long count = 0;
  for (int n = 0; n < 3000; ++n) {
    const Vec2 p(rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0));
    for (const auto& m : flockmap::core::measure(g, truth, p, r_s, c_v, rng)) {
      const double z = (m.value - truth[static_cast<std::size_t>(m.cell)]) / std::sqrt(m.variance);
      sum += z;
      sum2 += z * z;
      ++count;
    }
  }
  const double mean = sum / static_cast<double>(count);
  const double var = sum2 / static_cast<double>(count) - mean * mean;
  std::printf("measure(): %ld standardised errors, mean %.4f, variance %.4f\n", count, mean, var);
  CHECK(count > 80000);
  CHECK(std::abs(mean) < 0.02);
  CHECK(std::abs(var - 1.0) < 0.03);
}

TEST_CASE("Rng: deterministic, uniform in [0, 1), standard normal", "[random]") {
  Rng a(123), b(123), c(124);
  for (int i = 0; i < 100; ++i) {
    const std::uint64_t x = a.next_u64();
    CHECK(x == b.next_u64());
    CHECK(x != c.next_u64());
  }
  CHECK(flockmap::core::derive_seed(1, 0) != flockmap::core::derive_seed(1, 1));
  CHECK(flockmap::core::derive_seed(1, 0) != flockmap::core::derive_seed(2, 0));
  CHECK(flockmap::core::derive_seed(1, 0) == flockmap::core::derive_seed(1, 0));

  constexpr int kN = 1000000;
  Rng u(7);
  double umin = 1.0, umax = 0.0, usum = 0.0;
  for (int i = 0; i < kN; ++i) {
    const double x = u.uniform();
    umin = std::min(umin, x);
    umax = std::max(umax, x);
    usum += x;
  }
  CHECK(umin >= 0.0);
  CHECK(umax < 1.0);
  CHECK(usum / kN == Approx(0.5).margin(0.002));  // sd of the mean: sqrt(1/12 / n) = 0.0003

  // mean sd 0.001, variance sd sqrt(2 / n) = 0.0014
  Rng g(8);
  double sum = 0.0, sum2 = 0.0, sum4 = 0.0;
  for (int i = 0; i < kN; ++i) {
    const double x = g.normal();
    sum += x;
    sum2 += x * x;
    sum4 += x * x * x * x;
  }
  const double mean = sum / kN;
  const double var = sum2 / kN - mean * mean;
  std::printf("Rng::normal: mean %.5f, variance %.5f, fourth moment %.4f over %d draws\n", mean,
              var, sum4 / kN, kN);
  CHECK(std::abs(mean) < 0.005);
  CHECK(std::abs(var - 1.0) < 0.007);
  CHECK(sum4 / kN == Approx(3.0).margin(0.05));  // a normal's kurtosis, sd about 0.0098
}

TEST_CASE("LatticeField interpolation is exact for a bilinear function", "[field]") {
  // f(x, y) = 1.5 - 2 x + 0.75 y + 0.5 x y on x = -1 : 0.5 : 1, y = 2 : 0.25 : 2.75
  const auto f = [](double x, double y) { return 1.5 - 2.0 * x + 0.75 * y + 0.5 * x * y; };
  const int nx = 5, ny = 4;
  std::vector<double> values;
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) values.push_back(f(-1.0 + 0.5 * ix, 2.0 + 0.25 * iy));
  }
  const LatticeField field(-1.0, 2.0, 0.5, 0.25, nx, ny, values);
  Rng rng(9);
  for (int n = 0; n < 500; ++n) {
    const double x = rng.uniform(-1.0, 1.0), y = rng.uniform(2.0, 2.75);
    CHECK(field.at(Vec2(x, y)) == Approx(f(x, y)).margin(1e-12));
  }
  CHECK(field.at(Vec2(1.0, 2.75)) == Approx(f(1.0, 2.75)).margin(1e-12));  // the far corner
  CHECK(field.at(Vec2(-1.0, 2.0)) == Approx(f(-1.0, 2.0)).margin(1e-12));
  CHECK_THROWS_AS(field.at(Vec2(1.1, 2.5)), std::out_of_range);
  CHECK_THROWS_AS(field.at(Vec2(0.0, 1.9)), std::out_of_range);
  CHECK_THROWS_AS(LatticeField(0.0, 0.0, 1.0, 1.0, 2, 2, {1.0, 2.0, 3.0}), std::invalid_argument);
}

TEST_CASE("read_lattice_field_csv", "[field]") {
  SECTION("a good file, rows in any order") {
    // f = x + 10 y on x in {0, 1, 2}, y in {0, 0.5}
    const TempFile f("good.csv", "x,y,value\n2,0.5,7\n0,0,0\n1,0,1\n2,0,2\n0,0.5,5\n1,0.5,6\n");
    const auto field = flockmap::core::read_lattice_field_csv(f.path());
    REQUIRE(field);
    CHECK(field->at(Vec2(0.0, 0.0)) == Approx(0.0).margin(1e-12));
    CHECK(field->at(Vec2(2.0, 0.5)) == Approx(7.0).margin(1e-12));
    CHECK(field->at(Vec2(1.5, 0.25)) == Approx(1.5 + 2.5).margin(1e-12));
  }

  SECTION("defects are rejected with the line") {
    // line 1 is the header
    CHECK_THAT(read_error("missing.csv", "x,y,value\n0,0,0\n1,0,1\n0,1,5\n"),
               Contains(":4:") && Contains("complete lattice"));
    CHECK_THAT(read_error("badnum.csv", "x,y,value\n0,0,0\n1,0,abc\n0,1,5\n1,1,6\n"),
               Contains(":3:") && Contains("abc"));
    CHECK_THAT(read_error("trailing.csv", "x,y,value\n0,0,0\n1,0,1\n0,1x,5\n1,1,6\n"),
               Contains(":4:") && Contains("1x"));
    CHECK_THAT(read_error("nan.csv", "x,y,value\n0,0,0\n1,0,1\n0,1,5\n1,1,nan\n"),
               Contains(":5:") && Contains("nan"));
    CHECK_THAT(read_error("columns.csv", "x,y,value\n0,0,0\n1,0\n"), Contains(":3:"));
    CHECK_THAT(read_error("extra.csv", "x,y,value\n0,0,0,9\n"), Contains(":2:"));
    CHECK_THAT(read_error("duplicate.csv", "x,y,value\n0,0,0\n0,0,1\n"),
               Contains(":3:") && Contains("duplicate"));
    CHECK_THAT(read_error("header.csv", "x,y,v\n0,0,0\n"), Contains(":1:"));
    CHECK_THAT(read_error("uneven.csv", "x,y,value\n0,0,0\n1,0,1\n3,0,3\n0,1,0\n1,1,1\n3,1,3\n"),
               Contains("evenly spaced"));
  }

  SECTION("a missing file") {
    CHECK_THROWS_AS(flockmap::core::read_lattice_field_csv("/nonexistent/flockmap/field.csv"),
                    std::runtime_error);
  }
}
