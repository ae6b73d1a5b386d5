// How the pause watch tells a thread stuck on a lock from one that is only slow
// (thread_wait.hpp; DdsBus::watch_pauses): a wait without a deadline on a mutex or a condition
// counts, a timed wait, a sleep and a thread that runs do not.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

#include <catch2/catch.hpp>

#include "thread_wait.hpp"

using flockmap::dds::detail::this_thread_id;
using flockmap::dds::detail::waits_without_deadline;

namespace {
// Runs `wait` on a thread of its own and returns what waits_without_deadline says of it once
// it has been in its wait for a while (the first answer that is not "", or the last one).
template <class Wait>
std::string seen_waiting(Wait wait, const std::function<void()>& release) {
  std::atomic<long> tid{0};
  std::thread t([&] {
    tid = this_thread_id();
    wait();
  });
  while (tid.load() == 0) std::this_thread::yield();
  std::string seen;
  for (int i = 0; i < 40 && seen.empty(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
    seen = waits_without_deadline(tid.load());
  }
  release();
  t.join();
  return seen;
}

// A condition a thread waits on until open() (with or without a deadline).
struct Gate {
  std::mutex mutex;
  std::condition_variable opened;
  bool open_ = false;
  void open() {
    {
      std::lock_guard<std::mutex> held(mutex);
      open_ = true;
    }
    opened.notify_all();
  }
};
}  // namespace

TEST_CASE("a thread stuck on a mutex, or on a condition without a deadline, is seen so") {
  std::mutex m;
  m.lock();
  const std::string on_mutex = seen_waiting([&] { std::lock_guard<std::mutex> held(m); },
                                            [&] { m.unlock(); });
  CHECK_FALSE(on_mutex.empty());

  Gate gate;
  const std::string on_condition = seen_waiting(
      [&] {
        std::unique_lock<std::mutex> held(gate.mutex);
        gate.opened.wait(held, [&] { return gate.open_; });
      },
      [&] { gate.open(); });
  CHECK_FALSE(on_condition.empty());
}

TEST_CASE("a timed wait, a sleep or a thread that runs is not a wait without a deadline") {
  Gate gate;
  const std::string timed = seen_waiting(
      [&] {
        std::unique_lock<std::mutex> held(gate.mutex);
        while (!gate.open_) gate.opened.wait_for(held, std::chrono::seconds(10));
      },
      [&] { gate.open(); });
  CHECK(timed.empty());

  std::atomic<bool> stop{false};
  const std::string sleeping = seen_waiting(
      [&] {
        while (!stop) std::this_thread::sleep_for(std::chrono::milliseconds(5));
      },
      [&] { stop = true; });
  CHECK(sleeping.empty());

  std::atomic<bool> halt{false};
  const std::string running = seen_waiting(
      [&] {
        while (!halt) {
        }
      },
      [&] { halt = true; });
  CHECK(running.empty());

  CHECK(waits_without_deadline(-1).empty());
  CHECK(waits_without_deadline(0).empty());
}
