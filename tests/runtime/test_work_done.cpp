// An abort after a process's work is done ends it with the status it had decided (and says
// so); before that, an abort is a crash as always.
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <string>

#include "flockmap/runtime/process.hpp"

namespace {

// Runs `body` in a child process; returns its wait status and what it wrote on stderr.
template <class Body>
int in_child(Body body, std::string& err) {
  int fds[2];
  REQUIRE(pipe(fds) == 0);
  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    close(fds[0]);
    dup2(fds[1], STDERR_FILENO);
    signal(SIGABRT, SIG_DFL);  // not Catch's handler: the child aborts as a process would
    body();
    _exit(99);
  }
  close(fds[1]);
  char buf[512];
  for (ssize_t n; (n = read(fds[0], buf, sizeof buf)) > 0;) err.append(buf, static_cast<std::size_t>(n));
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  return status;
}

}  // namespace

TEST_CASE("an abort after the work is done exits with the decided status", "[runtime]") {
  std::string err;
  const int status = in_child(
      [] {
        if (flockmap::runtime::work_done(3, "flockmap-test") != 3) _exit(98);
        std::abort();
      },
      err);
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 3);
  CHECK(err.find("flockmap-test: aborted inside Fast DDS after its work was done") !=
        std::string::npos);
  CHECK(err.find("exit status 3") != std::string::npos);
}

TEST_CASE("an abort before the work is done is still a crash", "[runtime]") {
  std::string err;
  const int status = in_child([] { std::abort(); }, err);
  REQUIRE(WIFSIGNALED(status));
  CHECK(WTERMSIG(status) == SIGABRT);
  CHECK(err.empty());
}

TEST_CASE("the first decided status is the one kept", "[runtime]") {
  std::string err;
  const int status = in_child(
      [] {
        flockmap::runtime::work_done(0, "flockmap-test");
        flockmap::runtime::work_done(1, "flockmap-test");
        std::abort();
      },
      err);
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 0);
}
