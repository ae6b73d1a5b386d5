#include "thread_wait.hpp"

#include <cstdlib>
#include <fstream>
#include <sstream>

#include <sys/syscall.h>
#include <unistd.h>

namespace flockmap::dds::detail {

long this_thread_id() { return static_cast<long>(::syscall(SYS_gettid)); }

std::string waits_without_deadline(long tid) {
  if (tid <= 0) return "";
  std::ifstream f("/proc/self/task/" + std::to_string(tid) + "/syscall");
  std::string line;
  if (!std::getline(f, line)) return "";
  // "NR ARG1 ARG2 ARG3 ARG4 ..." in hex; a thread that runs reads "running", one stopped
  // outside a syscall "-1 ...". futex(uaddr, op, val, timeout, ...).
  std::istringstream in(line);
  long nr = -1;
  std::string op_text, timeout_text, word;
  if (!(in >> nr >> word >> op_text >> word >> timeout_text)) return "";
  if (nr != SYS_futex) return "";
  const unsigned long op = std::strtoul(op_text.c_str(), nullptr, 16) & 0x7fu;
  constexpr unsigned long kWait = 0, kWaitBitset = 9;  // FUTEX_WAIT, FUTEX_WAIT_BITSET
  if ((op != kWait && op != kWaitBitset) ||
      std::strtoul(timeout_text.c_str(), nullptr, 16) != 0) {
    return "";
  }
  return line;
}

}  // namespace flockmap::dds::detail
