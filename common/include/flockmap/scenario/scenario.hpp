#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "flockmap/core/consensus.hpp"
#include "flockmap/core/field.hpp"
#include "flockmap/core/flocking.hpp"
#include "flockmap/core/fusion.hpp"
#include "flockmap/core/grid.hpp"
#include "flockmap/core/path.hpp"
#include "flockmap/core/types.hpp"

namespace flockmap::scenario {

/// Every parameter of a run. A scenario file holds all of them (see scenarios/paper.yaml for
/// the meaning of each); load_scenario() checks them before anything runs.
struct Scenario {
  std::string name;
  std::string description;
  std::uint64_t seed = 1;

  struct FieldSpec {
    std::vector<core::Gaussian> gaussians;  ///< used when file is empty
    std::string
        file;  ///< CSV lattice "x,y,value" (load_scenario resolves it against the file's folder)
  } field;

  struct GridSpec {
    double x_min = -5.5, x_max = 5.5, y_min = -5.0, y_max = 5.0, spacing = 0.5;
  } grid;

  struct AgentsSpec {
    int count = 7;
    /// Agent ids 0 .. capacity-1 may take part (agents joining a running swarm use the ids
    /// from count on); readers and limits are sized from it. Default: count.
    int capacity = 0;
    /// Either explicit start positions (size == count) or a start region sampled with the seed.
    std::vector<core::Vec2> positions;
    double start_x_min = 0, start_x_max = 0, start_y_min = 0, start_y_max = 0;
    /// One sensing range per agent (size == count).
    std::vector<double> sensing_range;
    double comm_range = 1.2;
    int informed = 2;
    int sense_every = 1;     ///< steps between measurements (a consensus run follows each)
    int estimate_every = 1;  ///< steps between published fused estimates (and the last step)
    /// The speed no agent exceeds: its velocity is clamped to it at every step (and each
    /// clamp counted). An agent then moves at most max_speed dt per step, the bound on which
    /// who can be whose neighbour rests (docs/LOCALITY.md). Default 4 x leader.speed.
    double max_speed = 0.0;
  } agents;

  core::ConsensusParams consensus;  ///< design, c_v, f_w1, f_w2
  int consensus_iterations = 10;    ///< L per sensing step
  core::TemporalMode temporal = core::TemporalMode::weighted;

  /// Flocking gains; r is agents.comm_range and d = r / k_c (both filled in on load).
  core::FlockingParams flocking;
  double k_c = 1.2;

  struct LeaderSpec {
    double speed = 0.4;
    core::Step hold_steps = 0;
  } leader;

  double dt = 0.02;
  /// Number of steps; nullopt = until the path ends (total_steps() computes it).
  std::optional<core::Step> steps;

  /// Where the file came from, for messages ("<built-in paper>" for the embedded default).
  std::string source;

  // ---- derived, for every binary alike ----
  core::Grid make_grid() const;
  std::unique_ptr<core::Field> make_field() const;
  core::SweepPath make_path() const;
  /// The number of steps the run takes.
  core::Step total_steps() const;
  /// Start positions of all agents: the explicit list, or a seeded random sequential placement
  /// in the start region in which each agent is at least d / 2 from the others and within
  /// comm_range of an earlier one (so the start is connected). Throws ScenarioError if the
  /// region cannot hold them.
  std::vector<core::Vec2> start_positions() const;
  double min_sensing_range() const;
};

/// A scenario or option that cannot be used. what() reads "FILE: KEY: REASON".
class ScenarioError : public std::runtime_error {
 public:
  ScenarioError(const std::string& source, const std::string& key, const std::string& reason);
  const std::string& source() const { return source_; }
  const std::string& key() const { return key_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string source_, key_, reason_;
};

/// Loads and validates a scenario file: every key present (or explicitly optional), no unknown
/// key, every value of the right type and range. Throws ScenarioError.
Scenario load_scenario(const std::string& path);
/// The same from YAML text; `source` names it in messages.
Scenario parse_scenario(const std::string& yaml_text, const std::string& source);
/// The built-in default, scenarios/paper.yaml embedded at build time.
Scenario builtin_paper_scenario();
const std::string& builtin_paper_yaml();

/// Command-line overrides shared by every binary (each optional).
struct Overrides {
  std::optional<int> agents;
  std::optional<std::uint64_t> seed;
  std::optional<core::WeightDesign> weights;
  std::optional<core::TemporalMode> temporal;
};
/// Applies overrides and re-validates (for instance --agents against agents.positions, or
/// informed > agents). --agents N scales a start region's area by N / count (about the centre
/// of its top edge) so the swarm starts as densely as the file says. Throws ScenarioError
/// with key "--agents" etc.
void apply_overrides(Scenario& s, const Overrides& o);

/// The resolved scenario as YAML in the file format (every value filled in), such that
/// parse_scenario(to_yaml(s)) gives s back.
std::string to_yaml(const Scenario& s);

/// The first key at which two scenarios written by to_yaml() differ, with both values
/// ("agents.comm_range: 1.2 here, 1.5 there"); empty if they are the same but for comments
/// (to_yaml() names the file each was resolved from).
std::string first_difference(const std::string& here, const std::string& there);

}  // namespace flockmap::scenario
