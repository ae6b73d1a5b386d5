#pragma once

// The content filters of the leader topic (each agent's reader takes only the commands
// addressed to it) and of the consensus topic (only the iterates that name it). The writer
// applies the filter before sending (writer-side filtering: the other agents' processes never
// receive the sample).
//
// Fast DDS's built-in SQL filter would do ("recipient = %0"), but on Fast DDS 2.9 every
// evaluation of it deserializes the sample into a DynamicData whose reset throws and catches
// std::invalid_argument several times: measured, the leader spent about as much CPU as an
// agent. This filter reads the recipient with the generated type support instead. Both sides
// must register it (register_recipient_filter) under the same class name, or Fast DDS falls
// back to filtering in the reader.

#include <cstdint>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/rtps/common/SerializedPayload.h>

namespace flockmap::dds {

inline constexpr const char* kRecipientFilterClass = "FLOCKMAP_RECIPIENT";
/// The expression the filter accepts on the leader topic; its one parameter is the
/// recipient's agent id.
inline constexpr const char* kRecipientFilterExpression = "recipient = %0";
/// The same class on the consensus topic: an iterate goes only to the agents it names (its
/// sender's neighbours of the step, and the members it leaves out). The parameter is the
/// reader's agent id, for the reader's whole life, so no change of it has to reach the writer
/// while samples flow.
inline constexpr const char* kNeighbourFilterExpression = "neighbours contains %0";

/// How many times this process's writers evaluated the filter (one per sample and matched
/// filtering reader): what writer-side filtering costs the sender.
std::uint64_t filter_evaluations();

/// Whether the serialized iterate `payload` names `agent` (in `neighbours` or `without`): what
/// the consensus topic's filter decides. Reads no further than the two lists; false for a
/// payload too short for what it announces.
bool iterate_names(const eprosima::fastrtps::rtps::SerializedPayload_t& payload,
                   std::int32_t agent);

/// Registers the filter factory with `participant`. Throws std::runtime_error if it cannot.
void register_recipient_filter(eprosima::fastdds::dds::DomainParticipant* participant);

}  // namespace flockmap::dds
