#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "flockmap.h"  // generated from idl/flockmap.idl
#include "flockmap/protocol/locality.hpp"
#include "flockmap/protocol/messages.hpp"

/// Conversion between the wire types (IDL) and the protocol structs, with the checks a
/// receiver makes: a sample that breaks a rule of the IDL is rejected with the reason, never
/// used. Doubles are copied as they are, so a DDS run reproduces the reference bit for bit.
namespace flockmap::dds {

/// What a receiver accepts.
struct Limits {
  int agents = 0;        ///< ids 0 .. agents-1
  /// M(0), the members at step 0, are ids 0 .. members-1 (agents.count; the others may only
  /// join). Negative: every id (a tool or a test that knows no scenario).
  int members = -1;
  int cells = 0;         ///< cell ids 0 .. cells-1
  int rounds = 0;        ///< consensus rounds 0 .. rounds-1
  core::Step steps = 0;  ///< steps 0 .. steps-1
  int track_every = 1;   ///< agents send a PoseTrack every this many steps (its longest)
  int sense_every = 1;   ///< agents send a measurement every this many steps
  /// Who receives whose poses (protocol/locality.hpp): an agent's pose writer is in the
  /// partition of its tile, its beacon writer in "beacon", and its pose reader in the tiles
  /// around it and "beacon". Not enabled: one writer and reader in the default partition.
  protocol::LocalityPlan locality;

  /// What physics and the scenario allow (docs/FAULT_MODEL.md). Empty `sensing_range`: not
  /// checked (a tool that knows no scenario).
  std::vector<double> sensing_range;  ///< r_s of each agent id 0 .. agents-1
  double c_v = 0.0;                   ///< the measurement model's noise constant (5)
  /// The largest confidence W one step's consensus can give a cell: 1/V at its smallest,
  /// max r_s^2 / c_v, under ratio consensus (Metropolis averages never exceed their largest
  /// input); under the paper's weight designs a weight w_ii <= 1.
  double max_step_confidence = 0.0;

  /// Whether the physical bounds are checked.
  bool physical() const { return !sensing_range.empty(); }
  /// The variance of a reading by agent `a`, V = (d^2 + c_v) / r_s^2 with 0 <= d <= r_s, lies
  /// in [min_variance(a), max_variance(a)].
  double min_variance(int a) const;
  double max_variance(int a) const;
  /// The largest fused confidence Wbar a cell can have at `step`: a sum of one W per sensing
  /// step up to it.
  double max_confidence(core::Step step) const;
};

/// Fills the physical bounds of `l` (sensing_range, c_v, max_step_confidence) for agent ids
/// 0 .. l.agents-1 from the scenario's values: agent id K has range `ranges[K % size]`.
void set_physical_bounds(Limits& l, const std::vector<double>& ranges, double c_v, bool ratio);

/// Each fills `out` (every field, so an object can be reused). Built with type objects
/// (FLOCKMAP_TYPE_OBJECTS, idl/CMakeLists.txt), the generated constructors of the wire types
/// register every type object of the IDL again, which costs tens of microseconds; senders and
/// receivers therefore keep one object per type.
void to_wire(const protocol::Pose& m, wire::Pose& out);
void to_wire(const protocol::Iterate& m, wire::Iterate& out);
void to_wire(const protocol::LeaderCommand& m, wire::LeaderCommand& out);
void to_wire(const protocol::RoleAnnouncement& m, wire::RoleAnnouncement& out);
void to_wire(const protocol::LeaderState& m, wire::LeaderState& out);
void to_wire(const protocol::MeasurementReport& m, wire::MeasurementReport& out);
void to_wire(const protocol::EstimateReport& m, wire::EstimateReport& out);
/// A track: one agent's poses of consecutive steps. @pre !track.empty().
void to_wire(const std::vector<protocol::Pose>& track, wire::PoseTrack& out);

/// The wire type of a protocol message.
template <class Msg>
struct WireOf;
template <>
struct WireOf<protocol::Pose> {
  using type = wire::Pose;
};
template <>
struct WireOf<protocol::Iterate> {
  using type = wire::Iterate;
};
template <>
struct WireOf<protocol::LeaderCommand> {
  using type = wire::LeaderCommand;
};
template <>
struct WireOf<protocol::RoleAnnouncement> {
  using type = wire::RoleAnnouncement;
};
template <>
struct WireOf<protocol::LeaderState> {
  using type = wire::LeaderState;
};
template <>
struct WireOf<protocol::MeasurementReport> {
  using type = wire::MeasurementReport;
};
template <>
struct WireOf<protocol::EstimateReport> {
  using type = wire::EstimateReport;
};
template <>
struct WireOf<std::vector<protocol::Pose>> {
  using type = wire::PoseTrack;
};

/// Each returns "" and fills `out`, or returns why the sample is malformed.
std::string from_wire(const wire::Pose& w, const Limits& l, protocol::Pose& out);
std::string from_wire(const wire::Iterate& w, const Limits& l, protocol::Iterate& out);
std::string from_wire(const wire::LeaderCommand& w, const Limits& l, protocol::LeaderCommand& out);
std::string from_wire(const wire::RoleAnnouncement& w, const Limits& l,
                      protocol::RoleAnnouncement& out);
std::string from_wire(const wire::LeaderState& w, const Limits& l, protocol::LeaderState& out);
std::string from_wire(const wire::MeasurementReport& w, const Limits& l,
                      protocol::MeasurementReport& out);
std::string from_wire(const wire::EstimateReport& w, const Limits& l,
                      protocol::EstimateReport& out);
std::string from_wire(const wire::PoseTrack& w, const Limits& l, std::vector<protocol::Pose>& out);

/// A scenario's text longer than this is refused (no real one comes near).
inline constexpr std::size_t kMaxScenarioBytes = 1 << 20;

/// The most bytes (CDR, with its encapsulation) a genuine sample of wire type W can take in
/// a swarm of these limits: every sequence as long as a receiver accepts. A receiver refuses
/// a longer payload before it deserialises it (fastddsgen's code checks no IDL bound, and
/// allocates what a sequence's length says, up to the payload's size).
template <class W>
std::size_t largest_sample_bytes(const Limits& l);

/// FNV-1a of a resolved scenario's text (scenario::to_yaml): what processes compare first.
std::uint64_t scenario_hash(const std::string& scenario_yaml);

/// What a flockmap participant announces in its user data, seen in discovery before any
/// sample: "flockmap protocol=V scenario=HHHHHHHHHHHHHHHH" (16 hex digits).
std::string participant_user_data(std::uint32_t protocol, std::uint64_t scenario_hash);
/// Reads it back; false if `data` is not of that form (another program, a tool).
bool parse_participant_user_data(const std::vector<std::uint8_t>& data, std::uint32_t& protocol,
                                 std::uint64_t& scenario_hash);

}  // namespace flockmap::dds
