#pragma once

// The content filter of the leader topic: each agent's reader takes only the commands
// addressed to it, and the leader's writer applies the filter before sending (writer-side
// filtering: the other agents' processes never receive the sample).
//
// Fast DDS's built-in SQL filter would do ("recipient = %0"), but on Fast DDS 2.9 every
// evaluation of it deserializes the sample into a DynamicData whose reset throws and catches
// std::invalid_argument several times: measured, the leader spent about as much CPU as an
// agent. This filter reads the recipient with the generated type support instead. Both sides
// must register it (register_recipient_filter) under the same class name, or Fast DDS falls
// back to filtering in the reader.

#include <fastdds/dds/domain/DomainParticipant.hpp>

namespace flockmap::dds {

inline constexpr const char* kRecipientFilterClass = "FLOCKMAP_RECIPIENT";
/// The only expression the filter accepts; its one parameter is the recipient's agent id.
inline constexpr const char* kRecipientFilterExpression = "recipient = %0";

/// Registers the filter factory with `participant`. Throws std::runtime_error if it cannot.
void register_recipient_filter(eprosima::fastdds::dds::DomainParticipant* participant);

}  // namespace flockmap::dds
