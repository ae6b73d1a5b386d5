#pragma once

// What a thread of this process is waiting for, read from Linux's /proc: how the pause watch
// tells a participant in Fast DDS's deadlock from one that is only slow (DdsBus::watch_pauses).

#include <string>

namespace flockmap::dds::detail {

/// The calling thread's id (Linux: gettid).
long this_thread_id();

/// If thread `tid` of this process waits, without a deadline, for a lock or a condition (a
/// futex wait with no timeout, from /proc/self/task/TID/syscall), that syscall line; else "".
/// A thread in Fast DDS's deadlock waits for a mutex without one; a timed wait (the event
/// thread's own between its timers, a send's with a timeout), a sleep, or a thread that runs
/// is "".
std::string waits_without_deadline(long tid);

}  // namespace flockmap::dds::detail
