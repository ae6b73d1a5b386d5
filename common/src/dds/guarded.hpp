#pragma once

// The type support DdsBus registers for every topic (bus_impl.cpp): the one fastddsgen
// generates, made safe to share between threads and to hand hostile bytes. Private to the bus;
// in a header of its own so that the fuzz targets (tests/fuzz) and test_guarded receive
// through the very same code.

#include <cstddef>
#include <cstdint>
#include <exception>
#include <mutex>
#include <string>

#include <fastdds/rtps/common/InstanceHandle.h>
#include <fastdds/rtps/common/SerializedPayload.h>

namespace flockmap::dds::detail {

// Why the payload this thread deserialised last was refused (Guarded), or "" (bus_impl.cpp).
extern thread_local std::string refused_payload;

// Why the sample this thread took last was refused before it was deserialised (too long, or
// unreadable), or "" if it was not; clears it.
std::string take_refusal();

// The type support fastddsgen generates for Fast DDS 2.9 computes an instance's key in buffers
// of its own (m_keyBuffer, m_md5), and a participant has one such object per type: its writer
// calls getKey() on the writing thread while its reader's history calls it on a DDS thread.
// ThreadSanitizer caught the two filling the buffer at once (flockmap/config, in an agent),
// which can give a sample another instance's handle. One at a time.
//
// And a payload longer than a genuine sample of the swarm can be is refused before it is
// deserialised (fastddsgen's code checks no IDL bound: a hostile sample with long sequences
// would be held whole); so is one whose deserialisation throws (a boolean byte other than 0
// or 1, a malformed encapsulation: Fast CDR's BadParamException, which the generated code
// does not catch; Fast DDS deserialises on its receive thread, where it would end the
// process). The reader that took it learns why (take_refusal) and reports it as a refused
// sample.
template <class PubSub>
class Guarded final : public PubSub {
 public:
  explicit Guarded(std::size_t largest) : largest_(largest) {
    this->m_typeSize = static_cast<std::uint32_t>(largest);  // the readers' payload size
  }
  bool getKey(void* data, eprosima::fastrtps::rtps::InstanceHandle_t* handle,
              bool force_md5) override {
    std::lock_guard<std::mutex> held(mutex_);
    return PubSub::getKey(data, handle, force_md5);
  }
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    if (payload->length > largest_) {
      refused_payload = "a sample of " + std::to_string(payload->length) +
                        " bytes, more than the " + std::to_string(largest_) +
                        " a genuine one can take";
      return true;  // taken, and refused by the reader (see take_refusal)
    }
    try {
      return PubSub::deserialize(payload, data);
    } catch (const std::exception& e) {
      refused_payload = std::string("could not be deserialised: ") + e.what();
      return true;
    }
  }

 private:
  std::mutex mutex_;
  std::size_t largest_;
};

}  // namespace flockmap::dds::detail
