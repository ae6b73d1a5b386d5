#include "recipient_filter.hpp"

#include <charconv>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>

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

class RecipientFilter final : public fdds::IContentFilter {
 public:
  RecipientFilter(const fdds::TopicDataType* type, std::int32_t recipient)
      : type_(type), recipient_(recipient) {}

  bool evaluate(const SerializedPayload& payload, const FilterSampleInfo& /*info*/,
                const GUID_t& /*reader*/) const override {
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

class RecipientFilterFactory final : public fdds::IContentFilterFactory {
 public:
  ReturnCode_t create_content_filter(const char* filter_class_name, const char* type_name,
                                     const fdds::TopicDataType* data_type,
                                     const char* filter_expression,
                                     const ParameterSeq& filter_parameters,
                                     fdds::IContentFilter*& filter_instance) override {
    if (std::strcmp(filter_class_name, kRecipientFilterClass) != 0 || data_type == nullptr ||
        std::strcmp(type_name, "flockmap::wire::LeaderCommand") != 0) {
      return ReturnCode_t::RETCODE_BAD_PARAMETER;
    }
    // nullptr: only the parameters change.
    if (filter_expression != nullptr &&
        std::strcmp(filter_expression, kRecipientFilterExpression) != 0) {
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
    if (filter_instance == nullptr) {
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
    delete static_cast<RecipientFilter*>(filter_instance);
    return ReturnCode_t::RETCODE_OK;
  }
};

#pragma GCC diagnostic pop

}  // namespace

void register_recipient_filter(fdds::DomainParticipant* participant) {
  // Stateless, so one for every participant of the process; it outlives them all.
  static RecipientFilterFactory factory;
  if (participant->register_content_filter_factory(kRecipientFilterClass, &factory) !=
      ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("could not register the leader topic's content filter");
  }
}

}  // namespace flockmap::dds
