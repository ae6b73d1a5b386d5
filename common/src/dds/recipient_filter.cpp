#include "recipient_filter.hpp"

#include <atomic>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastcdr/exceptions/Exception.h>
#include <fastdds/dds/topic/IContentFilter.hpp>
#include <fastdds/dds/topic/IContentFilterFactory.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>

#include "flockmap.h"

namespace flockmap::dds {

namespace fdds = eprosima::fastdds::dds;
using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;

namespace {

// Fast DDS's filter interfaces have no virtual destructor; instances are only ever deleted
// through their own type (delete_content_filter below).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnon-virtual-dtor"

std::atomic<std::uint64_t> g_evaluations{0};

class RecipientFilter final : public fdds::IContentFilter {
 public:
  RecipientFilter(const fdds::TopicDataType* type, std::int32_t recipient)
      : type_(type), recipient_(recipient) {}

  bool evaluate(const SerializedPayload& payload, const FilterSampleInfo& /*info*/,
                const GUID_t& /*reader*/) const override {
    g_evaluations.fetch_add(1, std::memory_order_relaxed);
    // One object per thread, reused (the generated constructor re-registers type objects).
    static thread_local wire::LeaderCommand w;
    // deserialize() only reads the payload; it reports a malformed one by returning false.
    auto* type = const_cast<fdds::TopicDataType*>(type_);
    if (!type->deserialize(const_cast<SerializedPayload*>(&payload), &w)) return false;
    return w.recipient() == recipient_;
  }

  void set_recipient(std::int32_t r) { recipient_ = r; }

 private:
  const fdds::TopicDataType* type_;
  std::int32_t recipient_;
};

class NeighbourFilter final : public fdds::IContentFilter {
 public:
  explicit NeighbourFilter(std::int32_t reader) : reader_(reader) {}

  bool evaluate(const SerializedPayload& payload, const FilterSampleInfo& /*info*/,
                const GUID_t& /*reader*/) const override {
    g_evaluations.fetch_add(1, std::memory_order_relaxed);
    return iterate_names(payload, reader_);
  }

  void set_reader(std::int32_t r) { reader_ = r; }

 private:
  std::int32_t reader_;
};

class RecipientFilterFactory final : public fdds::IContentFilterFactory {
 public:
  ReturnCode_t create_content_filter(const char* filter_class_name, const char* type_name,
                                     const fdds::TopicDataType* data_type,
                                     const char* filter_expression,
                                     const ParameterSeq& filter_parameters,
                                     fdds::IContentFilter*& filter_instance) override {
    const bool command = std::strcmp(type_name, "flockmap::wire::LeaderCommand") == 0;
    const bool iterate = std::strcmp(type_name, "flockmap::wire::Iterate") == 0;
    if (std::strcmp(filter_class_name, kRecipientFilterClass) != 0 || data_type == nullptr ||
        !(command || iterate)) {
      return ReturnCode_t::RETCODE_BAD_PARAMETER;
    }
    // nullptr: only the parameters change.
    if (filter_expression != nullptr &&
        std::strcmp(filter_expression,
                    command ? kRecipientFilterExpression : kNeighbourFilterExpression) != 0) {
      return ReturnCode_t::RETCODE_BAD_PARAMETER;
    }
    if (filter_parameters.length() != 1 || filter_parameters[0] == nullptr) {
      return ReturnCode_t::RETCODE_BAD_PARAMETER;
    }
    const char* text = filter_parameters[0];
    const char* end = text + std::strlen(text);
    std::int32_t recipient = 0;
    const auto [at, error] = std::from_chars(text, end, recipient);
    if (error != std::errc() || at != end || recipient < 0) {
      return ReturnCode_t::RETCODE_BAD_PARAMETER;
    }
    if (iterate) {
      if (filter_instance == nullptr) {
        filter_instance = new NeighbourFilter(recipient);
      } else {
        static_cast<NeighbourFilter*>(filter_instance)->set_reader(recipient);
      }
    } else if (filter_instance == nullptr) {
      filter_instance = new RecipientFilter(data_type, recipient);
    } else {
      static_cast<RecipientFilter*>(filter_instance)->set_recipient(recipient);
    }
    return ReturnCode_t::RETCODE_OK;
  }

  ReturnCode_t delete_content_filter(const char* filter_class_name,
                                     fdds::IContentFilter* filter_instance) override {
    if (std::strcmp(filter_class_name, kRecipientFilterClass) != 0) {
      return ReturnCode_t::RETCODE_BAD_PARAMETER;
    }
    // Both kinds are deleted through their own type (no virtual destructor).
    if (auto* n = dynamic_cast<NeighbourFilter*>(filter_instance)) {
      delete n;
    } else {
      delete static_cast<RecipientFilter*>(filter_instance);
    }
    return ReturnCode_t::RETCODE_OK;
  }
};

#pragma GCC diagnostic pop

}  // namespace

// An iterate names its recipients in `neighbours` and `without`, after agent, step, round and
// degree: read that far in the CDR and no further (the cells are most of the sample).
bool iterate_names(const eprosima::fastrtps::rtps::SerializedPayload_t& payload,
                   std::int32_t agent) {
  try {
    eprosima::fastcdr::FastBuffer buffer(reinterpret_cast<char*>(payload.data), payload.length);
    eprosima::fastcdr::Cdr cdr(buffer, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN,
                               eprosima::fastcdr::Cdr::DDS_CDR);
    cdr.read_encapsulation();
    std::int32_t sender = 0, round = 0, degree = 0;
    std::int64_t step = 0;
    cdr >> sender >> step >> round >> degree;
    for (int list = 0; list < 2; ++list) {  // neighbours, then without
      std::uint32_t count = 0;
      cdr >> count;
      for (std::uint32_t i = 0; i < count; ++i) {  // a short count runs out of payload: throws
        std::int32_t n = 0;
        cdr >> n;
        if (n == agent) return true;
      }
    }
  } catch (const eprosima::fastcdr::exception::Exception&) {
    // Malformed: nobody's (the receiver would refuse it anyway).
  }
  return false;
}

std::uint64_t filter_evaluations() { return g_evaluations.load(std::memory_order_relaxed); }

void register_recipient_filter(fdds::DomainParticipant* participant) {
  // Stateless, so one for every participant of the process; it outlives them all.
  static RecipientFilterFactory factory;
  if (participant->register_content_filter_factory(kRecipientFilterClass, &factory) !=
      ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("could not register the leader topic's content filter");
  }
}

}  // namespace flockmap::dds
