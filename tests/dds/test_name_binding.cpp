// Which participant speaks for a name (name_binding.hpp): the first one; a second waits and
// takes over when the first goes (under --secure that take-over is no loss: the same process
// made anew, bus_impl.cpp), and two that both live on are reported after the grace.
#include <chrono>

#include <catch2/catch.hpp>

#include "name_binding.hpp"

using flockmap::dds::detail::NameBinding;

namespace {
NameBinding::Prefix prefix(unsigned char k) {
  NameBinding::Prefix p;
  p.value[0] = k;
  return p;
}
const auto kBinds = [](const std::string&) { return true; };
}  // namespace

TEST_CASE("the first participant keeps a name; a second waits and takes over when it goes") {
  NameBinding names;
  const auto t0 = NameBinding::Clock::now();
  REQUIRE(names.discovered("flockmap-agent-3", prefix(1), 3, t0));
  CHECK_FALSE(names.discovered("flockmap-agent-3", prefix(2), 3, t0));
  CHECK(names.sender_of(prefix(1)).agent == 3);
  CHECK(names.sender_of(prefix(2)).agent == -1);
  const auto left = names.left("flockmap-agent-3", prefix(1), 3);
  CHECK(left.bound);
  CHECK(left.taken_over);
  CHECK(names.sender_of(prefix(2)).agent == 3);
  const auto last = names.left("flockmap-agent-3", prefix(2), 3);
  CHECK(last.bound);
  CHECK_FALSE(last.taken_over);  // no one left to speak for it
}

TEST_CASE("a take-over says whether the new participant is of the same process") {
  // GUID prefix: vendor (2 bytes), host (2), process (4), then the participant's own.
  auto of = [](unsigned char process, unsigned char participant) {
    NameBinding::Prefix p;
    p.value[4] = process;
    p.value[8] = participant;
    return p;
  };
  NameBinding names;
  const auto t0 = NameBinding::Clock::now();
  names.discovered("flockmap-agent-2", of(7, 0), 2, t0);
  names.discovered("flockmap-agent-2", of(7, 1), 2, t0);  // made anew by process 7
  const auto anew = names.left("flockmap-agent-2", of(7, 0), 2);
  CHECK(anew.taken_over);
  CHECK(anew.same_process);
  names.discovered("flockmap-agent-2", of(9, 0), 2, t0);  // another process: a restart
  const auto restart = names.left("flockmap-agent-2", of(7, 1), 2);
  CHECK(restart.taken_over);
  CHECK_FALSE(restart.same_process);
}

TEST_CASE("a waiting participant that goes first changes nothing") {
  NameBinding names;
  const auto t0 = NameBinding::Clock::now();
  names.discovered("flockmap-agent-0", prefix(1), 0, t0);
  names.discovered("flockmap-agent-0", prefix(2), 0, t0);
  const auto left = names.left("flockmap-agent-0", prefix(2), 0);
  CHECK_FALSE(left.bound);
  CHECK_FALSE(left.taken_over);
  CHECK(names.sender_of(prefix(1)).agent == 0);
}

TEST_CASE("two that both live on past the grace are a name taken twice") {
  NameBinding names;
  const auto t0 = NameBinding::Clock::now();
  const auto lease = std::chrono::seconds(4);
  names.discovered("flockmap-leader", prefix(1), -1, t0);
  names.discovered("flockmap-leader", prefix(2), -1, t0);
  CHECK(names.taken_twice(t0 + lease, lease + lease / 2, kBinds).empty());
  CHECK(names.taken_twice(t0 + 2 * lease, lease + lease / 2, kBinds) != "");
  names.left("flockmap-leader", prefix(1), -1);  // gone within the grace: nothing to say
  CHECK(names.taken_twice(t0 + 2 * lease, lease + lease / 2, kBinds).empty());
}

TEST_CASE("this process's own name is never taken") {
  NameBinding names;
  names.bind_self("flockmap-agent-2", prefix(9));
  CHECK_FALSE(names.discovered("flockmap-agent-2", prefix(3), 2));
  CHECK(names.left("flockmap-agent-2", prefix(3), 2).bound == false);
  CHECK(names.sender_of(prefix(3)).agent == -1);
}
