#include "flockmap/protocol/locality.hpp"

#include <algorithm>
#include <cmath>

namespace flockmap::protocol {

LocalityPlan LocalityPlan::for_swarm(double r, double d, int beacon_every) {
  LocalityPlan plan;
  if (!(r > 0.0) || !std::isfinite(d) || d < 0.0 || beacon_every < 1) return plan;
  plan.beacon_every = beacon_every;
  // Anchors move about every r/4 of travel; tiles of r/2 keep the disc's ragged edge (the
  // tiles that meet it but stick out) within about r/2 of it.
  plan.hysteresis = r / 4.0;
  plan.tile = r / 2.0;
  plan.reach = r + 2.0 * (beacon_every + 2) * d + 2.0 * plan.hysteresis;
  // A reader reads the tiles of a square of side 2 reach around its anchor: with agents that
  // can move far in a step, more than kMaxRingTiles of them (a partition each, in every
  // discovery message of the reader) cost more than they save, and a speed of a million made
  // billions (flockmap sim: std::bad_alloc). Then every pose goes to everyone, as with an
  // unbounded speed.
  const double side = 2.0 * plan.reach / plan.tile + 2.0;
  if (!(side * side <= kMaxRingTiles)) return LocalityPlan{};
  return plan;
}

Tile tile_of(const LocalityPlan& plan, core::Vec2 q) {
  return {static_cast<std::int32_t>(std::floor(q.x() / plan.tile)),
          static_cast<std::int32_t>(std::floor(q.y() / plan.tile))};
}

std::vector<Tile> tiles_around(const LocalityPlan& plan, core::Vec2 anchor) {
  const double s = plan.tile, r = plan.reach;
  const Tile lo = tile_of(plan, anchor - core::Vec2(r, r));
  const Tile hi = tile_of(plan, anchor + core::Vec2(r, r));
  std::vector<Tile> tiles;
  for (std::int32_t x = lo.x; x <= hi.x; ++x) {
    for (std::int32_t y = lo.y; y <= hi.y; ++y) {
      // Distance from the anchor to the tile's square (0 inside it).
      const double dx = std::max({x * s - anchor.x(), 0.0, anchor.x() - (x + 1) * s});
      const double dy = std::max({y * s - anchor.y(), 0.0, anchor.y() - (y + 1) * s});
      if (dx * dx + dy * dy <= r * r) tiles.push_back({x, y});
    }
  }
  return tiles;  // sorted: x, then y
}

std::string partition_of(Tile t) {
  return "tile/" + std::to_string(t.x) + "/" + std::to_string(t.y);
}

PoseRing::Change PoseRing::update(core::Vec2 q) {
  Change change;
  if (!plan_.enabled()) return change;
  if (placed_ && (q - anchor_).norm() <= plan_.hysteresis) return change;
  anchor_ = q;
  const Tile tile = tile_of(plan_, q);
  std::vector<Tile> tiles = tiles_around(plan_, q);
  change.writer = !placed_ || tile != writer_tile_;
  change.reader = !placed_ || tiles != reader_tiles_;
  if (placed_) {
    writer_moves_ += change.writer ? 1 : 0;
    reader_moves_ += change.reader ? 1 : 0;
  }
  placed_ = true;
  writer_tile_ = tile;
  reader_tiles_ = std::move(tiles);
  return change;
}

bool PoseRing::reads(Tile t) const {
  return std::binary_search(reader_tiles_.begin(), reader_tiles_.end(), t);
}

}  // namespace flockmap::protocol
