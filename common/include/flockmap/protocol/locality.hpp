#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "flockmap/core/types.hpp"

/// Neighbour-only poses: which agents' poses an agent receives (docs/LOCALITY.md).
///
/// The plane is cut into square tiles. An agent publishes each pose into one tile, the tile
/// of its anchor, and reads every tile that meets the disc of radius `reach` around its
/// anchor. The anchor is the agent's position, moved to the current one only when the agent
/// has gone farther than `hysteresis` from it, so that a writer or reader changes what it is
/// matched with rarely, not at every tile border it wobbles over. Every `beacon_every`-th
/// pose, and an agent's first pose after it (re)joins, goes to everyone.
///
/// The guarantee: a reader i is matched with a writer j whenever |q_i - q_j| <=
/// matched_within() = reach - 2 hysteresis (both anchors are within `hysteresis` of their
/// agents), whatever tiles they are in. Over DDS a tile is a partition; in the in-memory hub
/// the same rule decides which endpoint sees a pose.
namespace flockmap::protocol {

struct Tile {
  std::int32_t x = 0, y = 0;
  friend bool operator==(Tile a, Tile b) { return a.x == b.x && a.y == b.y; }
  friend bool operator!=(Tile a, Tile b) { return !(a == b); }
  friend bool operator<(Tile a, Tile b) { return a.x != b.x ? a.x < b.x : a.y < b.y; }
};

struct LocalityPlan {
  double tile = 0.0;        ///< side of a tile; 0: no locality (every pose to everyone)
  double reach = 0.0;       ///< a reader reads the tiles meeting this disc around its anchor
  double hysteresis = 0.0;  ///< an anchor moves when its agent is farther than this from it
  int beacon_every = 1;     ///< every pose of a step that is a multiple goes to everyone

  bool enabled() const { return tile > 0.0; }
  /// The distance within which reader and writer are always matched.
  double matched_within() const { return reach - 2.0 * hysteresis; }
  bool beacon(core::Step t) const { return !enabled() || t % beacon_every == 0; }

  /// The plan for agents of communication range r that move at most d per step, with a
  /// beacon every `beacon_every` steps. An agent j that i does not read was, when it last
  /// sent i a pose (its beacon, at most beacon_every steps before), farther than
  /// matched_within(); the plan makes that r + 2 (beacon_every + 2) d, so that the bound of
  /// local waiting (r + |t - s| d from j's pose of step s) still excludes j while its next
  /// beacon is on its way, both having moved, and the two of them two steps apart. No
  /// locality for an unbounded speed (d infinite), r <= 0, or a ring of more than
  /// kMaxRingTiles tiles (d large against r: a speed of 15 with the paper's r and dt).
  static LocalityPlan for_swarm(double r, double d, int beacon_every);
  static constexpr double kMaxRingTiles = 1024;
};

/// Whether an agent's pose of `step` goes to everyone: at a beacon step, at its first pose
/// after a gap (`previous`, its pose before, is not of step - 1: a start or a rejoin, and no
/// one may know where it is), and while it announces a membership change or a handover still
/// to take effect (all must agree on those; they are rare, and a fault-free run has none).
inline bool to_everyone(const LocalityPlan& plan, core::Step step, core::Step previous,
                        bool announces) {
  return plan.beacon(step) || previous != step - 1 || announces;
}

/// Tile of a point.
Tile tile_of(const LocalityPlan& plan, core::Vec2 q);

/// Every tile that meets the disc of radius plan.reach around `anchor`, sorted.
std::vector<Tile> tiles_around(const LocalityPlan& plan, core::Vec2 anchor);

/// The partition name of a tile over DDS ("tile/X/Y").
std::string partition_of(Tile t);

/// One agent's anchor (its writer's and its reader's). update() moves it as the agent moves
/// and says whether the writer's tile or the reader's tiles changed.
class PoseRing {
 public:
  PoseRing() = default;
  explicit PoseRing(const LocalityPlan& plan) : plan_(plan) {}

  struct Change {
    bool writer = false, reader = false;
  };
  /// The agent is now at q. The first call places the anchor.
  Change update(core::Vec2 q);

  bool placed() const { return placed_; }
  Tile writer_tile() const { return writer_tile_; }
  const std::vector<Tile>& reader_tiles() const { return reader_tiles_; }
  /// Whether this reader reads tile t.
  bool reads(Tile t) const;
  /// How many times the writer's tile, and the reader's set of tiles, changed after the
  /// first placing.
  std::uint64_t writer_moves() const { return writer_moves_; }
  std::uint64_t reader_moves() const { return reader_moves_; }

 private:
  LocalityPlan plan_;
  bool placed_ = false;
  core::Vec2 anchor_ = core::Vec2::Zero();
  Tile writer_tile_;
  std::vector<Tile> reader_tiles_;
  std::uint64_t writer_moves_ = 0, reader_moves_ = 0;
};

}  // namespace flockmap::protocol
