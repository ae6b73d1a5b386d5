// The pictures of a results folder: every one written as a valid PNG and SVG of its size,
// heat maps that follow their data (and only their data), the CSV readers' errors, and the
// path simplification that keeps big runs fast to draw.
#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "flockmap/plot/colour_map.hpp"
#include "flockmap/plot/csv_table.hpp"
#include "flockmap/plot/maps_figure.hpp"
#include "flockmap/plot/plot_results.hpp"
#include "flockmap/plot/raster.hpp"
#include "flockmap/plot/results_error.hpp"
#include "flockmap/plot/simplify.hpp"
#include "flockmap/scenario/scenario.hpp"
#include "flockmap/sim/swarm.hpp"

namespace fs = std::filesystem;
using namespace flockmap;
using Catch::Matchers::Contains;

namespace {

fs::path temp_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("flockmap-test-plot-" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void spit(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << text;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// The paper scenario cut to 600 steps (the flock has swept part of the first lane, so the
// map has known and unknown cells), run once and shared by the tests.
const fs::path& sim_folder() {
  static const fs::path dir = [] {
    scenario::Scenario s = scenario::builtin_paper_scenario();
    s.steps = 600;
    const fs::path d = temp_dir("sim");
    sim::run_sim(s, d, {});
    return d;
  }();
  return dir;
}

// A copy of the sim folder's input files (no pictures).
fs::path copy_of_sim(const std::string& name) {
  const fs::path d = temp_dir(name);
  for (const char* f : {"scenario.yaml", "map.csv", "trajectories.csv", "series.csv"}) {
    fs::copy_file(sim_folder() / f, d / f);
  }
  return d;
}

std::uint32_t big_endian(const std::string& bytes, std::size_t at) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(bytes[at + i]);
  return v;
}

}  // namespace

TEST_CASE("plot_results writes every picture as a PNG and an SVG of its size", "[plot]") {
  const fs::path dir = copy_of_sim("all");
  const auto start = std::chrono::steady_clock::now();
  const std::vector<plot::Picture> pictures = plot::plot_results(dir);
  const std::chrono::duration<double> took = std::chrono::steady_clock::now() - start;
  std::printf("plot_results on 600 steps x 7 agents: %.3f s\n", took.count());

  REQUIRE(pictures.size() == std::size(plot::kResultsPictures));
  for (std::size_t i = 0; i < pictures.size(); ++i) {
    const plot::Picture& p = pictures[i];
    const std::string name = plot::kResultsPictures[i];
    INFO(name);
    CHECK(p.png == dir / (name + ".png"));
    CHECK(p.svg == dir / (name + ".svg"));
    REQUIRE(fs::is_regular_file(p.png));
    REQUIRE(fs::is_regular_file(p.svg));
    CHECK(p.png_width == static_cast<int>(std::ceil(p.width * plot::kPngScale)));
    CHECK(p.png_height == static_cast<int>(std::ceil(p.height * plot::kPngScale)));
    // a figure, not a thumbnail or a banner
    CHECK(p.width >= 400.0);
    CHECK(p.height >= 200.0);
    CHECK(p.width <= 1200.0);
    CHECK(p.height <= 1200.0);

    // PNG: the 8-byte signature, then the IHDR chunk with width and height (big-endian).
    const std::string png = slurp(p.png);
    REQUIRE(png.size() > 33);
    CHECK(png.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0);
    CHECK(png.compare(12, 4, "IHDR") == 0);
    CHECK(big_endian(png, 16) == static_cast<std::uint32_t>(p.png_width));
    CHECK(big_endian(png, 20) == static_cast<std::uint32_t>(p.png_height));
    const plot::Raster raster = plot::read_png(p.png);  // and it decodes
    CHECK(raster.width == p.png_width);
    CHECK(raster.height == p.png_height);

    // SVG: an XML header, then the svg element in points.
    const std::string svg = slurp(p.svg);
    CHECK(svg.rfind("<?xml", 0) == 0);
    const std::size_t root = svg.find("<svg");
    REQUIRE(root != std::string::npos);
    CHECK(svg.find("width=\"" + std::to_string(static_cast<int>(p.width)) + "pt\"", root) !=
          std::string::npos);
    CHECK(svg.find("</svg>") != std::string::npos);
  }

  // The maps sheet is as big as its layout says.
  const scenario::Scenario s = scenario::load_scenario((dir / "scenario.yaml").string());
  const plot::MapsLayout layout = plot::maps_layout(s.make_grid());
  CHECK(pictures[0].png_width == static_cast<int>(std::ceil(layout.width * plot::kPngScale)));
  CHECK(pictures[0].png_height == static_cast<int>(std::ceil(layout.height * plot::kPngScale)));
}

TEST_CASE("the maps sheet draws the estimate it is given, where it is, and nowhere else",
          "[plot][maps]") {
  // Two folders that differ only in the estimate of a block of cells: low in one, high in
  // the other, both inside the truth's range, so the shared colour scale does not move.
  const scenario::Scenario s = scenario::load_scenario((sim_folder() / "scenario.yaml").string());
  const core::Grid grid = s.make_grid();
  const plot::MapData map = plot::read_map(sim_folder() / "map.csv", grid);
  const double lo = *std::min_element(map.truth.begin(), map.truth.end());
  const double hi = *std::max_element(map.truth.begin(), map.truth.end());
  REQUIRE(hi > lo);
  const int ix0 = 3, ix1 = 7, iy0 = 10, iy1 = 14;  // 5 x 5 cells left of centre
  auto in_block = [&](core::CellId k) {
    const int ix = k % grid.nx(), iy = k / grid.nx();
    return ix >= ix0 && ix <= ix1 && iy >= iy0 && iy <= iy1;
  };
  auto folder_with_block = [&](const std::string& name, double value) {
    const fs::path d = copy_of_sim(name);
    const auto lines = lines_of(slurp(sim_folder() / "map.csv"));
    std::string out = lines[0] + "\n";
    for (core::CellId k = 0; k < grid.size(); ++k) {
      std::string line = lines[static_cast<std::size_t>(k) + 1];
      if (in_block(k)) {  // x,y,truth,estimate,...: replace the fourth field
        std::size_t a = 0;
        for (int f = 0; f < 3; ++f) a = line.find(',', a) + 1;
        const std::size_t b = line.find(',', a);
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.17g", value);
        line = line.substr(0, a) + buf + line.substr(b);
      }
      out += line + "\n";
    }
    spit(d / "map.csv", out);
    return plot::plot_results(d)[0];
  };
  const plot::Picture low = folder_with_block("block-low", lo + 0.05 * (hi - lo));
  const plot::Picture high = folder_with_block("block-high", lo + 0.95 * (hi - lo));
  const plot::Raster a = plot::read_png(low.png);
  const plot::Raster b = plot::read_png(high.png);
  REQUIRE(a.width == b.width);
  REQUIRE(a.height == b.height);

  const plot::MapsLayout layout = plot::maps_layout(grid);
  auto pixel = [](double points) { return static_cast<int>(std::floor(points * plot::kPngScale)); };
  auto differing_in = [&](const plot::Rect& r) {
    int n = 0;
    for (int y = pixel(r.y); y <= pixel(r.bottom()) && y < a.height; ++y) {
      for (int x = pixel(r.x); x <= pixel(r.right()) && x < a.width; ++x) {
        n += a.at(x, y) != b.at(x, y) ? 1 : 0;
      }
    }
    return n;
  };

  // Every block cell's centre has changed colour in the estimate panel (and the error panel).
  int changed = 0, changed_error = 0, cells = 0;
  for (core::CellId k = 0; k < grid.size(); ++k) {
    if (!in_block(k)) continue;
    ++cells;
    const core::Vec2 e = plot::to_page(layout.estimate.plot, grid, grid.centre(k));
    changed += a.at(pixel(e.x()), pixel(e.y())) != b.at(pixel(e.x()), pixel(e.y())) ? 1 : 0;
    const core::Vec2 r = plot::to_page(layout.error.plot, grid, grid.centre(k));
    changed_error += a.at(pixel(r.x()), pixel(r.y())) != b.at(pixel(r.x()), pixel(r.y())) ? 1 : 0;
  }
  CHECK(cells == 25);
  CHECK(changed == cells);
  CHECK(changed_error == cells);

  // Inside the estimate's plotting area nothing changed outside the block (a pixel of slack
  // for antialiased edges).
  const double h = 0.5 * grid.spacing();
  const core::Vec2 block_top_left = plot::to_page(
      layout.estimate.plot, grid, grid.centre(iy1 * grid.nx() + ix0) + core::Vec2(-h, h));
  const core::Vec2 block_bottom_right = plot::to_page(
      layout.estimate.plot, grid, grid.centre(iy0 * grid.nx() + ix1) + core::Vec2(h, -h));
  int outside = 0;
  const plot::Rect& ep = layout.estimate.plot;
  for (int y = pixel(ep.y) + 2; y < pixel(ep.bottom()) - 1; ++y) {
    for (int x = pixel(ep.x) + 2; x < pixel(ep.right()) - 1; ++x) {
      const bool near_block =
          x >= pixel(block_top_left.x()) - 2 && x <= pixel(block_bottom_right.x()) + 2 &&
          y >= pixel(block_top_left.y()) - 2 && y <= pixel(block_bottom_right.y()) + 2;
      if (!near_block && a.at(x, y) != b.at(x, y)) ++outside;
    }
  }
  CHECK(outside == 0);

  // The truth and confidence panels (maps, axes, titles and colour bars) are untouched.
  CHECK(differing_in(layout.truth.frame) == 0);
  CHECK(differing_in(layout.confidence.frame) == 0);
}

TEST_CASE("a missing or malformed results file is bad input naming the file and line",
          "[plot][input]") {
  SECTION("no such folder") {
    CHECK_THROWS_AS(plot::plot_results(temp_dir("none") / "absent"), plot::ResultsError);
  }
  SECTION("a missing file") {
    const fs::path d = copy_of_sim("missing");
    fs::remove(d / "trajectories.csv");
    CHECK_THROWS_WITH(plot::plot_results(d), Contains("trajectories.csv") && Contains("missing"));
    CHECK_FALSE(fs::exists(d / "maps.png"));
  }
  SECTION("a field that is not a number") {
    const fs::path d = copy_of_sim("not-a-number");
    auto lines = lines_of(slurp(d / "series.csv"));
    lines[6] = "5,abc,0.1,0.2,0.3,4,1,7";  // line 7 of the file
    std::string text;
    for (const auto& l : lines) text += l + "\n";
    spit(d / "series.csv", text);
    CHECK_THROWS_WITH(plot::plot_results(d), Contains("series.csv:7") && Contains("'abc'"));
  }
  SECTION("a row too short") {
    const fs::path d = copy_of_sim("short-row");
    auto lines = lines_of(slurp(d / "trajectories.csv"));
    lines[3] = "0,2,1.5";
    std::string text;
    for (const auto& l : lines) text += l + "\n";
    spit(d / "trajectories.csv", text);
    CHECK_THROWS_WITH(plot::plot_results(d),
                      Contains("trajectories.csv:4") && Contains("expected 9 fields, got 3"));
  }
  SECTION("a map that does not fit the scenario's grid") {
    const fs::path d = copy_of_sim("short-map");
    auto lines = lines_of(slurp(d / "map.csv"));
    lines.pop_back();
    std::string text;
    for (const auto& l : lines) text += l + "\n";
    spit(d / "map.csv", text);
    CHECK_THROWS_WITH(
        plot::plot_results(d),
        Contains("map.csv") && Contains("expected 483 rows (a 23 x 21 grid), found 482"));
  }
  SECTION("an agent id beyond the scenario's agents") {
    const fs::path d = copy_of_sim("bad-agent");
    auto lines = lines_of(slurp(d / "trajectories.csv"));
    lines[1].replace(0, lines[1].find(',', 2), "0,9");
    std::string text;
    for (const auto& l : lines) text += l + "\n";
    spit(d / "trajectories.csv", text);
    CHECK_THROWS_WITH(plot::plot_results(d),
                      Contains("trajectories.csv:2") && Contains("agent 9 is not an agent id"));
  }
}

TEST_CASE("CsvTable reads numbers, nan and CRLF lines by column", "[plot][csv]") {
  const fs::path d = temp_dir("csv");
  spit(d / "t.csv", "a, b ,c\r\n1,nan,-2.5e-3\r\n\r\n+4, inf ,0\r\n");
  const plot::CsvTable t = plot::CsvTable::read(d / "t.csv", {"c", "a"});
  REQUIRE(t.rows() == 2);
  CHECK(t.column("a") == std::vector<double>{1.0, 4.0});
  CHECK(t.column("c") == std::vector<double>{-2.5e-3, 0.0});
  CHECK(t.line(1) == 4);  // the blank line 3 is skipped, not renumbered
  CHECK_THROWS_WITH(plot::CsvTable::read(d / "t.csv", {"z"}),
                    Contains("t.csv:1") && Contains("lacks column 'z'"));
  spit(d / "empty.csv", "");
  CHECK_THROWS_WITH(plot::CsvTable::read(d / "empty.csv", {}), Contains("empty.csv: empty file"));
}

TEST_CASE("simplify_polyline keeps every turn and drops what lies within the tolerance",
          "[plot][simplify]") {
  // An L of 2001 points: 1000 steps right, then 1000 steps up, with a wobble of 0.01.
  std::vector<core::Vec2> l;
  for (int i = 0; i <= 1000; ++i) l.emplace_back(i, 0.01 * ((i % 2) ? 1 : -1));
  for (int i = 1; i <= 1000; ++i) l.emplace_back(1000 + 0.01 * ((i % 2) ? 1 : -1), i);
  const auto keep = plot::simplify_polyline(l, 0.1);
  // The wobble is within 0.1 of the two legs, so only the ends and the corner remain.
  REQUIRE(keep.size() == 3);
  CHECK(keep[0] == 0);
  CHECK(keep[1] == 1000);
  CHECK(keep[2] == 2000);
  // A spike of 0.5 in the first leg is a turn: it stays.
  l[300].y() = 0.5;
  const auto spiked = plot::simplify_polyline(l, 0.1);
  CHECK(std::find(spiked.begin(), spiked.end(), 300u) != spiked.end());
  CHECK(plot::simplify_polyline({}, 0.1).empty());
  CHECK(plot::simplify_polyline({{0, 0}}, 0.1).size() == 1);
}

TEST_CASE("viridis is matplotlib's table", "[plot][colour]") {
  // Its first and last entries, and t = 0.5 halfway between entries 127 and 128:
  // ((0.128729 + 0.127568) / 2, (0.563265 + 0.566949) / 2, (0.551229 + 0.550556) / 2).
  const plot::Rgb first = plot::viridis(0.0), last = plot::viridis(1.0), mid = plot::viridis(0.5);
  CHECK(first.r == Approx(0.267004));
  CHECK(first.g == Approx(0.004874));
  CHECK(first.b == Approx(0.329415));
  CHECK(last.r == Approx(0.993248));
  CHECK(last.g == Approx(0.906157));
  CHECK(last.b == Approx(0.143936));
  CHECK(mid.r == Approx(0.1281485));
  CHECK(mid.g == Approx(0.565107));
  CHECK(mid.b == Approx(0.5508925));
}
