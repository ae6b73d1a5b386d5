#pragma once

// What a flockmap process does with the bytes of a sample of each topic, as far as it can be
// done without a DDS participant: the type support DdsBus registers (Guarded, guarded.hpp:
// the generated one behind a length check and an exception guard) deserialises the CDR
// payload (the reader's take, through a SerializedPayload_t), computes the instance key (the
// reader's history does, for a sample without a key hash), and the receive path converts and
// checks it (from_wire, DdsBus's readers) and hands an accepted message to the failure
// detector and the mailbox. Shared by the fuzz targets (fuzz_wire.cpp) and the seed writer (seeds.cpp).

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include <fastdds/rtps/common/InstanceHandle.h>
#include <fastdds/rtps/common/SerializedPayload.h>

#include "flockmap/dds/convert.hpp"
#include "flockmap/dds/peers.hpp"
#include "flockmap/protocol/mailbox.hpp"
#include "flockmap/runtime/process.hpp"
#include "flockmap/scenario/scenario.hpp"
#include "flockmapPubSubTypes.h"
#include "guarded.hpp"  // common/src/dds

namespace flockmap::fuzz {

/// The limits a process of the built-in paper scenario receives with (runtime::make_context),
/// physical bounds included (sensing range, variance, confidence: set_physical_bounds).
inline const dds::Limits& paper_limits() {
  static const dds::Limits limits = runtime::limits_of(scenario::builtin_paper_scenario());
  return limits;
}

/// The type support DdsBus registers for the wire type of PubSub (bus_impl.cpp), sized as in a
/// process of the paper scenario.
template <class PubSub>
dds::detail::Guarded<PubSub>& registered_type() {
  static dds::detail::Guarded<PubSub> type(
      dds::largest_sample_bytes<typename PubSub::type>(paper_limits()));
  return type;
}

/// Deserialises `size` bytes (a CDR payload, encapsulation header first) into `w` with the
/// type support `type`, as a reader does: false if the type support refuses them (its
/// deserialize fails, or it took them and left a refusal for the reader: Reader::take_all).
template <class PubSub, class Wire>
bool deserialize(PubSub& type, const std::uint8_t* data, std::size_t size, Wire& w) {
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(size));
  if (size > 0) std::memcpy(payload.data, data, size);
  payload.length = static_cast<std::uint32_t>(size);
  dds::detail::take_refusal();  // one of another sample
  if (!type.deserialize(&payload, &w)) return false;
  // The reader's history computes the key of a sample that came without one, whatever the
  // type support said of the payload (DataReaderHistory::compute_key_for_change).
  eprosima::fastrtps::rtps::InstanceHandle_t handle;
  type.getKey(&w, &handle, false);
  return dds::detail::take_refusal().empty();
}

/// Serialises `w` as a writer does (the seed corpus).
template <class PubSub, class Wire>
std::vector<std::uint8_t> serialize(PubSub& type, Wire& w) {
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&w)());
  if (!type.serialize(&w, &payload)) return {};
  return {payload.data, payload.data + payload.length};
}

}  // namespace flockmap::fuzz
