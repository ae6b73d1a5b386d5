// The type support DdsBus registers (Guarded, common/src/dds/guarded.hpp) refuses hostile
// payloads without throwing: Fast DDS deserialises on its receive thread (the key of a sample
// sent without a key hash), where an exception would end the process, and a payload longer
// than a genuine sample is refused before it is read. The reader that took a refused sample
// learns why (take_refusal). tests/fuzz found the generated type support throwing.
#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "flockmap/dds/convert.hpp"
#include "flockmap/runtime/process.hpp"
#include "flockmap/scenario/scenario.hpp"
#include "flockmapPubSubTypes.h"
#include "guarded.hpp"
#include "recipient_filter.hpp"

namespace {

using eprosima::fastrtps::rtps::SerializedPayload_t;
namespace fdd = flockmap::dds;  // not eprosima's

std::vector<std::uint8_t> serialized(flockmap::wire::Pose& w) {
  flockmap::wire::PosePubSubType type;
  SerializedPayload_t payload(type.getSerializedSizeProvider(&w)());
  REQUIRE(type.serialize(&w, &payload));
  return {payload.data, payload.data + payload.length};
}

SerializedPayload_t payload_of(const std::vector<std::uint8_t>& bytes) {
  SerializedPayload_t p(static_cast<std::uint32_t>(bytes.size()));
  std::copy(bytes.begin(), bytes.end(), p.data);
  p.length = static_cast<std::uint32_t>(bytes.size());
  return p;
}

}  // namespace

TEST_CASE("a boolean byte other than 0 or 1, a bad encapsulation, or too long a payload is "
          "refused, not thrown") {
  const fdd::Limits limits =
      flockmap::runtime::limits_of(flockmap::scenario::builtin_paper_scenario());
  const std::size_t largest = fdd::largest_sample_bytes<flockmap::wire::Pose>(limits);

  flockmap::wire::Pose w;
  w.agent(3);
  w.step(10);
  w.informed(false);
  const std::vector<std::uint8_t> plain = serialized(w);
  w.informed(true);
  const std::vector<std::uint8_t> informed = serialized(w);
  REQUIRE(plain.size() == informed.size());
  REQUIRE(informed.size() <= largest);
  std::size_t at = 0;
  while (at < plain.size() && plain[at] == informed[at]) ++at;
  REQUIRE(at < plain.size());  // the byte of `informed`

  std::vector<std::uint8_t> bad_bool = informed;
  bad_bool[at] = 2;
  std::vector<std::uint8_t> bad_header = informed;
  bad_header[0] = 0x7f;  // encapsulation: not a CDR kind

  flockmap::wire::PosePubSubType generated;
  fdd::detail::Guarded<flockmap::wire::PosePubSubType> guarded(largest);
  flockmap::wire::Pose out;
  fdd::detail::take_refusal();
  for (const auto* bytes : {&bad_bool, &bad_header}) {
    SerializedPayload_t p = payload_of(*bytes);
    // What fastddsgen 2.3 generates for Fast DDS 2.9 (the reason for the guard).
    CHECK_THROWS(generated.deserialize(&p, &out));
    CHECK_NOTHROW(guarded.deserialize(&p, &out));
    const std::string why = fdd::detail::take_refusal();
    CHECK(why.find("could not be deserialised") != std::string::npos);
    CHECK(fdd::detail::take_refusal().empty());  // taken once
  }

  // One byte more than the largest genuine pose of the swarm: refused unread.
  std::vector<std::uint8_t> too_long = informed;
  too_long.resize(largest + 1, 0);
  SerializedPayload_t p = payload_of(too_long);
  CHECK_NOTHROW(guarded.deserialize(&p, &out));
  CHECK(fdd::detail::take_refusal().find("more than the " + std::to_string(largest)) !=
        std::string::npos);

  SerializedPayload_t good = payload_of(informed);
  CHECK(guarded.deserialize(&good, &out));
  CHECK(fdd::detail::take_refusal().empty());
  CHECK(out.agent() == 3);
  CHECK(out.informed());
}

TEST_CASE("the consensus filter passes an iterate to the agents it names: its neighbours and "
          "the members it leaves out") {
  flockmap::wire::Iterate w;
  w.agent(3);
  w.step(10);
  w.round(2);
  w.degree(2);
  w.neighbours({1, 4});
  w.without({0, 6});
  w.sensing_range(1.0);
  w.cells({7, 8});
  w.x({0.5, 0.25});
  w.y({1.0, 1.0});
  w.variance({0.1, 0.1});
  flockmap::wire::IteratePubSubType type;
  SerializedPayload_t payload(type.getSerializedSizeProvider(&w)());
  REQUIRE(type.serialize(&w, &payload));
  for (std::int32_t a : {0, 1, 4, 6}) CHECK(fdd::iterate_names(payload, a));
  for (std::int32_t a : {2, 3, 5, 7, 8}) CHECK_FALSE(fdd::iterate_names(payload, a));
  w.without({});
  REQUIRE(type.serialize(&w, &payload));
  CHECK_FALSE(fdd::iterate_names(payload, 0));
  CHECK(fdd::iterate_names(payload, 4));
  // Cut short inside the lists: no one's.
  w.without({0, 6});
  REQUIRE(type.serialize(&w, &payload));
  // Encapsulation 4; agent 4, padding 4, step 8, round 4, degree 4, neighbours 4 + 2 x 4,
  // then the count of those left out and the first of them (0): 48 bytes.
  payload.length = 48;
  CHECK(fdd::iterate_names(payload, 0));
  CHECK_FALSE(fdd::iterate_names(payload, 6));
}
