// The choice of a Fast DDS participant id for a new process (no DDS participant).
#include <catch2/catch.hpp>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "flockmap/dds/participant.hpp"

using flockmap::dds::fresh_participant_id;

TEST_CASE("a new participant never takes a shared-memory port that a process used before",
          "[dds]") {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("flockmap-shm-test-" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  auto touch = [&](const std::string& name) { std::ofstream(dir / name) << ""; };
  // Domain 30: user unicast port of id i is 7400 + 250 * 30 + 11 + 2 i = 14911 + 2 i.
  CHECK(fresh_participant_id(30, dir.string()) == 0);
  touch("fastrtps_port14911");  // a live process's port
  touch("fastrtps_port14911_el");
  touch("fastrtps_port14913_el");  // a dead one's lock file, its segment gone
  touch("sem.fastrtps_port14915_mutex");  // a dead one's mutex only
  touch("fastrtps_port14919");  // beyond the first free id: no matter
  CHECK(fresh_participant_id(30, dir.string()) == 3);
  touch("fastrtps_port14917");
  CHECK(fresh_participant_id(30, dir.string()) == 5);
  // Another domain's ports are another range: 7400 + 250 * 31 + 11 = 15161.
  CHECK(fresh_participant_id(31, dir.string()) == 0);
  fs::remove_all(dir);
}

TEST_CASE("processes that ask for a participant id at once get different ids", "[dds]") {
  // Before the claim, every one of them looked at the same empty directory and took id 0.
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("flockmap-shm-claim-" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  constexpr int kAsking = 24;
  std::vector<int> ids(kAsking, -2);
  std::vector<std::thread> asking;
  for (int k = 0; k < kAsking; ++k) {
    asking.emplace_back([&, k] { ids[static_cast<std::size_t>(k)] = fresh_participant_id(32, dir.string()); });
  }
  for (std::thread& t : asking) t.join();
  const std::set<int> distinct(ids.begin(), ids.end());
  CHECK(distinct.size() == static_cast<std::size_t>(kAsking));
  CHECK(*distinct.begin() == 0);
  CHECK(*distinct.rbegin() == kAsking - 1);
  // A claim lasts as long as its process: this one holds all 24, so the next is 24.
  CHECK(fresh_participant_id(32, dir.string()) == kAsking);
  fs::remove_all(dir);
}
