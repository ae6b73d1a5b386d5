// `flockmap run`: the local multi-process swarm. Spawns the monitor, the leader and N agent
// processes on this computer, shows progress, waits, and summarises.
#include <fcntl.h>
#include <poll.h>
#include <spawn.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include "flockmap/app/command.hpp"
#include "flockmap/runtime/options.hpp"
#include "flockmap/runtime/process.hpp"
#include "flockmap/monitor/live_view.hpp"
#include "flockmap/plot/plot_results.hpp"

namespace fs = std::filesystem;

namespace flockmap::app {

using namespace flockmap::runtime;  // options, exit statuses, process set-up

namespace {

struct RunOptions {
  ScenarioOptions scenario;
  DdsCliOptions dds;
  std::string out;
  std::string http;
  bool ros2 = false;
  std::string http_token_file;
  bool quiet = false;
  bool no_plots = false;
};

struct Child {
  std::string name;  // "monitor", "leader", "agent 3"
  pid_t pid = -1;
  bool essential = false;     // the run cannot complete without it
  std::optional<int> status;  // wait status once it has exited
};

std::string describe_status(int status) {
  if (WIFEXITED(status)) return fmt::format("exit status {}", WEXITSTATUS(status));
  if (WIFSIGNALED(status))
    return fmt::format("killed by signal {} ({})", WTERMSIG(status), strsignal(WTERMSIG(status)));
  return "ended";
}

// The JSON object in `path`, or null if there is none, it does not parse or is no object.
nlohmann::json read_json_object(const fs::path& path) {
  std::ifstream f(path);
  const nlohmann::json m = nlohmann::json::parse(f, nullptr, false);
  return m.is_object() ? m : nlohmann::json(nullptr);
}

// Why a process stopped, if it did because another participant used its role's name (its
// stats file says so: runtime::write_stats); "" otherwise.
std::string name_taken(const fs::path& stats) {
  const nlohmann::json st = read_json_object(stats);
  return st.is_object() && st.contains("name_taken") && st["name_taken"].is_string()
             ? st["name_taken"].get<std::string>()
             : std::string();
}

// The monitor's metrics.json in `out` (null: none, or unreadable).
nlohmann::json read_metrics(const fs::path& out) { return read_json_object(out / "metrics.json"); }

// Whether the monitor's results in `out` are whole: it writes metrics.json last, then
// removes its checkpoint (a monitor lost before that is restarted from the checkpoint).
bool complete_results(const fs::path& out) {
  if (fs::exists(out / "checkpoint.json")) return false;
  const nlohmann::json m = read_metrics(out);
  return m.is_object() && m.value("status", "") == "complete";
}

// Starts `argv` with stdout to `out_fd` (or a log) and stderr to `log`, in its own process
// group (a Ctrl-C reaches the launcher, which stops everyone in order) and asked to die with
// the launcher (no orphans if the launcher is killed).
pid_t spawn(const std::vector<std::string>& argv, const fs::path& log, int stdout_fd) {
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("fork failed: ") + std::strerror(errno));
  if (pid == 0) {
    setpgid(0, 0);
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    const int err = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (err >= 0) dup2(err, STDERR_FILENO);
    dup2(stdout_fd >= 0 ? stdout_fd : (err >= 0 ? err : STDERR_FILENO), STDOUT_FILENO);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    std::fprintf(stderr, "flockmap run: cannot start %s: %s\n", args[0], std::strerror(errno));
    _exit(127);
  }
  return pid;
}

std::atomic<bool>* g_interrupted = nullptr;
extern "C" void on_interrupt(int /*sig*/) {
  if (g_interrupted != nullptr) g_interrupted->store(true);
}

void reap(std::vector<Child>& children) {
  for (auto& c : children) {
    if (c.status) continue;
    int status = 0;
    if (waitpid(c.pid, &status, WNOHANG) == c.pid) c.status = status;
  }
}

// SIGTERM, up to `grace` for them to leave cleanly, then SIGKILL.
void stop_all(std::vector<Child>& children, std::chrono::milliseconds grace) {
  for (auto& c : children) {
    if (!c.status) kill(c.pid, SIGTERM);
  }
  const auto deadline = std::chrono::steady_clock::now() + grace;
  while (std::chrono::steady_clock::now() < deadline) {
    reap(children);
    bool all = true;
    for (const auto& c : children) all = all && c.status.has_value();
    if (all) return;
    usleep(20'000);
  }
  for (auto& c : children) {
    if (!c.status) {
      kill(c.pid, SIGKILL);
      int status = 0;
      waitpid(c.pid, &status, 0);
      c.status = status;
    }
  }
}

// Fast DDS's shared-memory files that no live process maps and that appeared since `since`:
// left by this run's processes (a killed peer leaves its own files, and the ports it had open
// keep their files after their owners leave), and the claims of participant ids that no live
// process holds. Files of other swarms are mapped by their processes, or older than this run,
// and are left alone.
void remove_stale_shm_files(std::filesystem::file_time_type since) {
  // A mapping is named by device and inode: another mount namespace may have a /dev/shm file
  // of the same name (another swarm in another network namespace on the same domain).
  std::error_code ec;
  std::set<std::pair<std::uint64_t, std::uint64_t>> mapped;
  for (const auto& proc : fs::directory_iterator("/proc", ec)) {
    std::ifstream maps(proc.path() / "maps");
    for (std::string line; std::getline(maps, line);) {
      if (line.find("/fastrtps_") == std::string::npos) continue;
      std::istringstream in(line);
      std::string range, perms, offset, dev;
      std::uint64_t inode = 0;
      in >> range >> perms >> offset >> dev >> inode;
      const auto colon = dev.find(':');
      if (colon == std::string::npos) continue;
      const auto major = std::stoull(dev.substr(0, colon), nullptr, 16);
      const auto minor = std::stoull(dev.substr(colon + 1), nullptr, 16);
      mapped.insert({makedev(static_cast<unsigned>(major), static_cast<unsigned>(minor)), inode});
    }
  }
  for (const auto& f : fs::directory_iterator("/dev/shm", ec)) {
    const std::string name = f.path().filename().string();
    if (name.rfind("flockmap_claim_", 0) == 0) {
      // A participant id's claim (dds::fresh_participant_id): locked while its process lives.
      const int fd = ::open(f.path().c_str(), O_RDONLY | O_CLOEXEC);
      if (fd < 0) continue;
      if (::flock(fd, LOCK_EX | LOCK_NB) == 0) {
        std::error_code remove_ec;
        fs::remove(f.path(), remove_ec);
      }
      ::close(fd);
      continue;
    }
    if (name.rfind("fastrtps_", 0) != 0 && name.rfind("sem.fastrtps_", 0) != 0) continue;
    struct stat st {};
    if (stat(f.path().c_str(), &st) != 0) continue;
    if (mapped.count({static_cast<std::uint64_t>(st.st_dev), static_cast<std::uint64_t>(st.st_ino)}) > 0) continue;
    std::error_code time_ec;
    if (fs::last_write_time(f.path(), time_ec) < since || time_ec) continue;
    fs::remove(f.path(), time_ec);
  }
}

// Shared-memory segments of processes that died (kill -9) stay in /dev/shm; Fast DDS's tool
// removes those whose owner is gone (it leaves live ones alone).
void clean_shared_memory() {
  const pid_t pid = fork();
  if (pid == 0) {
    const int null = open("/dev/null", O_WRONLY);
    if (null >= 0) {
      dup2(null, STDOUT_FILENO);
      dup2(null, STDERR_FILENO);
    }
    execlp("fastdds", "fastdds", "shm", "clean", static_cast<char*>(nullptr));
    _exit(127);
  }
  if (pid > 0) {
    int status = 0;
    waitpid(pid, &status, 0);
  }
}

fs::path self_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::current_path() : exe.parent_path();
}

struct Progress {
  long long step = 0, total = 0;
  double coverage = 0.0, rmse = -1.0;
  int members = 0;
};

bool parse_progress(const std::string& line, Progress& p) {
  return std::sscanf(line.c_str(), "progress step=%lld total=%lld coverage=%lf rmse=%lf members=%d",
                     &p.step, &p.total, &p.coverage, &p.rmse, &p.members) == 5;
}

// --secure auto: a throwaway certificate set for this run's `agents` ids, made by
// scripts/make-certs.sh into DIR (mode 0700, keys 0600). Throws with the script's reason.
void make_throwaway_certificates(const fs::path& dir, int agents, bool quiet) {
  const char* env = std::getenv("FLOCKMAP_MAKE_CERTS");
  const std::string script = env != nullptr && *env != 0 ? env : FLOCKMAP_MAKE_CERTS;
  if (!fs::is_regular_file(script)) {
    throw std::runtime_error("--secure auto needs " + script +
                             " (scripts/make-certs.sh; FLOCKMAP_MAKE_CERTS names another)");
  }
  if (!quiet) std::cerr << "flockmap run: making a throwaway certificate set in " << dir.string() << "\n";
  const std::string command = "bash '" + script + "' '" + dir.string() + "' " +
                              std::to_string(agents) + " >'" + dir.string() + ".log' 2>&1";
  const int status = std::system(command.c_str());
  if (status != 0) {
    throw std::runtime_error("--secure auto: " + script + " failed; its output is in " +
                             dir.string() + ".log");
  }
}

int run_swarm(const RunOptions& given) {
  RunOptions o = given;
  const scenario::Scenario s = resolve_scenario(o.scenario);
  if (o.ros2 && !o.dds.secure.empty()) {
    throw scenario::ScenarioError("command line", "--ros2",
                                  "cannot be combined with --secure: the ROS 2 topics would need "
                                  "a certificate and permissions of their own (SROS 2)");
  }
  const bool auto_secure = o.dds.secure == "auto";
  if (auto_secure) o.dds.secure.clear();
  const dds::DdsOptions dds_options = to_dds_options(o.dds, s);  // validates the DDS options
  (void)dds_options;
  if (o.dds.secure.empty() && !auto_secure && !o.quiet) {
    std::cerr << "flockmap run: without --secure anyone on DDS domain " << o.dds.domain
              << " can speak for any process (--secure auto: certificates for this run)\n";
  }
  if (!o.http.empty()) {
    try {
      monitor::parse_http_endpoint(o.http);
    } catch (const std::invalid_argument& e) {
      throw scenario::ScenarioError("command line", "--http", e.what());
    }
  }
  std::string http_token_file;
  bool http_token = false;
  if (!o.http_token_file.empty() && o.http.empty()) {
    throw scenario::ScenarioError("command line", "--http-token-file", "needs --http");
  }
  if (!o.http.empty()) {
    try {
      http_token = !monitor::read_http_token(o.http_token_file).empty();  // before anything starts
    } catch (const std::invalid_argument& e) {
      throw scenario::ScenarioError("command line", "--http-token-file", e.what());
    }
    if (!o.http_token_file.empty()) http_token_file = fs::absolute(o.http_token_file).string();
  }
  const auto run_started = fs::file_time_type::clock::now() - std::chrono::seconds(1);
  const fs::path out = prepare_out_dir(o.out, s, "run");
  const fs::path logs = out / "logs";
  fs::create_directories(logs);
  if (auto_secure) {
    // Into the run's folder: the set is this run's, and goes with it.
    const fs::path certs = fs::absolute(out / "secure");
    std::error_code ec;
    fs::remove_all(certs, ec);
    make_throwaway_certificates(certs, std::max(s.agents.count, s.agents.capacity), o.quiet);
    o.dds.secure = certs.string();
  }
  // The children read the resolved scenario from a file of their own (the monitor rewrites
  // OUT/scenario.yaml while they start).
  const fs::path scenario_file = logs / "run-scenario.yaml";
  {
    std::ofstream f(scenario_file);
    f << scenario::to_yaml(s);
    if (!f) throw std::runtime_error(scenario_file.string() + ": cannot write");
  }
  const fs::path bin = self_dir();
  for (const char* b : {"flockmap-agent", "flockmap-leader", "flockmap-monitor"}) {
    if (!fs::exists(bin / b)) {
      throw std::runtime_error((bin / b).string() +
                               " is missing: build or install every flockmap binary");
    }
  }
  std::vector<std::string> common = {"--scenario", scenario_file.string()};
  for (const auto& a : dds_arguments(o.dds)) common.push_back(a);

  std::atomic<bool> interrupted{false};
  g_interrupted = &interrupted;
  struct sigaction sa {};
  sa.sa_handler = on_interrupt;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);

  int pipe_fds[2];
  if (pipe2(pipe_fds, O_CLOEXEC) != 0) throw std::runtime_error("pipe failed");
  std::vector<Child> children;
  auto args = [&](std::initializer_list<std::string> head, std::vector<std::string> tail = {}) {
    std::vector<std::string> v(head);
    v.insert(v.end(), common.begin(), common.end());
    v.insert(v.end(), tail.begin(), tail.end());
    return v;
  };
  std::vector<std::string> monitor_extra = {"--out", out.string()};
  if (!o.http.empty()) monitor_extra.insert(monitor_extra.end(), {"--http", o.http});
  if (o.ros2) monitor_extra.push_back("--ros2");
  if (!http_token_file.empty()) {
    monitor_extra.insert(monitor_extra.end(), {"--http-token-file", http_token_file});
  }
  children.push_back({"monitor",
                      spawn(args({(bin / "flockmap-monitor").string()}, monitor_extra),
                            logs / "monitor.log", pipe_fds[1]),
                      true,
                      {}});
  close(pipe_fds[1]);
  children.push_back({"leader",
                      spawn(args({(bin / "flockmap-leader").string()},
                                 {"--stats", (logs / "leader.stats.json").string()}),
                            logs / "leader.log", -1),
                      true,
                      {}});
  for (int i = 0; i < s.agents.count; ++i) {
    children.push_back(
        {fmt::format("agent {}", i),
         spawn(args({(bin / "flockmap-agent").string(), "--id", std::to_string(i)},
                    {"--stats", (logs / fmt::format("agent-{}.stats.json", i)).string()}),
               logs / fmt::format("agent-{}.log", i), -1),
         false,
         {}});
  }
  if (!o.quiet) {
    std::cerr << fmt::format(
        "flockmap run: {} agent processes, leader and monitor (profile {}, domain {}); logs in "
        "{}\n",
        s.agents.count, o.dds.profile, o.dds.domain, logs.string());
    if (!o.http.empty()) {
      std::cerr << "flockmap run: live view at http://" << o.http << "/"
                << (http_token ? " (open it with ?token=TOKEN)" : "") << "\n";
    }
  }

  const bool tty = !o.quiet && isatty(STDERR_FILENO);
  Progress progress;
  std::string pending;
  std::string failure;
  bool bad_input = false;
  std::map<std::string, std::string> agent_exits;
  // A lost leader is started again with --resume (a few times at most): the target is a
  // function of the step, so the run goes on as if nothing had happened. So is a lost monitor:
  // it takes up the run from its checkpoint, and the swarm's histories hold what came after.
  constexpr int kMaxRestarts = 3;
  int leader_restarts = 0;
  std::vector<std::string> leader_losses;
  int monitor_restarts = 0;
  std::vector<std::string> monitor_losses;
  auto restart_monitor = [&](Child& c) {
    close(pipe_fds[0]);
    if (pipe2(pipe_fds, O_CLOEXEC) != 0) throw std::runtime_error("pipe failed");
    std::vector<std::string> extra = monitor_extra;
    extra.push_back("--resume");
    c.pid = spawn(args({(bin / "flockmap-monitor").string()}, extra),
                  logs / fmt::format("monitor-restart-{}.log", monitor_restarts), pipe_fds[1]);
    close(pipe_fds[1]);
    c.status.reset();
    pending.clear();
  };
  auto last_print = std::chrono::steady_clock::now() - std::chrono::hours(1);
  bool monitor_open = true;
  while (true) {
    if (interrupted) {
      failure = "interrupted";
      break;
    }
    pollfd pfd{pipe_fds[0], POLLIN, 0};
    if (monitor_open && poll(&pfd, 1, 100) > 0) {
      char buf[4096];
      const ssize_t n = read(pipe_fds[0], buf, sizeof buf);
      if (n <= 0) {
        monitor_open = false;
      } else {
        pending.append(buf, static_cast<std::size_t>(n));
        std::size_t nl;
        while ((nl = pending.find('\n')) != std::string::npos) {
          const std::string line = pending.substr(0, nl);
          pending.erase(0, nl + 1);
          Progress p;
          if (parse_progress(line, p)) progress = p;
        }
      }
    } else if (!monitor_open) {
      usleep(50'000);
    }
    const auto now = std::chrono::steady_clock::now();
    if (!o.quiet && progress.total > 0 &&
        now - last_print > std::chrono::milliseconds(tty ? 200 : 5000)) {
      const std::string text =
          fmt::format("step {}/{}  coverage {:.3f}  rmse {}  agents {}", progress.step,
                      progress.total, progress.coverage,
                      progress.rmse < 0 ? std::string("-") : fmt::format("{:.4f}", progress.rmse),
                      progress.members);
      if (tty) {
        std::cerr << "\r" << text << "   " << std::flush;
      } else {
        std::cerr << text << "\n";
      }
      last_print = now;
    }
    reap(children);
    if (interrupted) {  // whatever the children did meanwhile, this is why they stop
      failure = "interrupted";
      break;
    }
    bool monitor_done = false;
    for (auto& c : children) {
      if (!c.status) continue;
      const bool ok = WIFEXITED(*c.status) && WEXITSTATUS(*c.status) == 0;
      if (c.name == "monitor") {
        const bool bad = WIFEXITED(*c.status) && WEXITSTATUS(*c.status) == kExitBadInput;
        // One that stopped on its own (exit 1) said why in its results; one that was killed
        // or crashed is started again if it left a checkpoint to take up.
        const bool lost = !ok && !bad && !WIFEXITED(*c.status);
        if (lost && monitor_restarts < kMaxRestarts &&
            std::filesystem::exists(out / "checkpoint.json")) {
          ++monitor_restarts;
          monitor_losses.push_back(describe_status(*c.status));
          if (!o.quiet) {
            std::cerr << (tty ? "\n" : "") << "flockmap run: the monitor was lost ("
                      << describe_status(*c.status) << "); restarting it\n";
          }
          restart_monitor(c);
          monitor_open = true;
          continue;
        }
        monitor_done = true;
        if (lost && complete_results(out)) {
          // It was lost after it had written every result and removed its checkpoint:
          // nothing is missing.
          monitor_losses.push_back(describe_status(*c.status) + ", after its results were complete");
          if (!o.quiet) {
            std::cerr << (tty ? "\n" : "") << "flockmap run: the monitor was lost ("
                      << describe_status(*c.status) << ") after it had written its complete "
                      << "results\n";
          }
        } else if (bad) {
          bad_input = true;  // for instance --http could not listen; monitor.log says why
          failure = "the monitor rejected its input";
        } else if (!ok) {
          // One that stopped on its own says why in its results.
          const nlohmann::json pm = WIFEXITED(*c.status) ? read_metrics(out) : nlohmann::json();
          failure = pm.is_object() && pm.value("status", "") == "incomplete" &&
                            pm.value("incomplete_reason", "") != ""
                        ? "the monitor could not complete the map: " +
                              pm["incomplete_reason"].get<std::string>()
                        : "the monitor was lost (" + describe_status(*c.status) + ")";
        }
      } else if (const std::string taken =
                     c.essential && !ok ? name_taken(logs / "leader.stats.json") : "";
                 !taken.empty()) {
        // Another participant calls itself the leader: a new leader would meet it too.
        failure = taken;
      } else if (c.essential && !ok && leader_restarts < kMaxRestarts &&
                 !(WIFEXITED(*c.status) && WEXITSTATUS(*c.status) == kExitBadInput)) {
        ++leader_restarts;
        leader_losses.push_back(describe_status(*c.status));
        if (!o.quiet) {
          std::cerr << (tty ? "\n" : "") << "flockmap run: the leader was lost ("
                    << describe_status(*c.status) << "); restarting it\n";
        }
        c.pid = spawn(args({(bin / "flockmap-leader").string()},
                           {"--resume", "--stats", (logs / "leader.stats.json").string()}),
                      logs / fmt::format("leader-restart-{}.log", leader_restarts), -1);
        c.status.reset();
      } else if (c.essential && !ok) {
        failure = "the leader was lost (" + describe_status(*c.status) + ")";
      } else if (!c.essential && !ok && agent_exits.count(c.name) == 0) {
        // An agent that stopped because another participant used its name ends the run: the
        // other one outlives it and then speaks for it unopposed (the swarm went on "without"
        // agent 0 while the squatter held its name, and hung: dds_squatter, 2 of 4 runs).
        std::string stem = c.name;
        std::replace(stem.begin(), stem.end(), ' ', '-');
        if (const std::string why = name_taken(logs / (stem + ".stats.json")); !why.empty()) {
          failure = why;
          continue;
        }
        agent_exits[c.name] = describe_status(*c.status);
        if (!o.quiet) {
          std::cerr << (tty ? "\n" : "") << "flockmap run: " << c.name << " was lost ("
                    << describe_status(*c.status) << "); the swarm goes on without it\n";
        }
      }
    }
    if (!failure.empty() || monitor_done) break;
  }
  if (tty && progress.total > 0) std::cerr << "\n";
  // A process that stopped because another participant used its role's name says which in
  // its stats: that is why the run failed, whatever else went wrong after it.
  if (!failure.empty()) {
    for (int i = 0; i < s.agents.count; ++i) {
      const std::string why = name_taken(logs / fmt::format("agent-{}.stats.json", i));
      if (!why.empty()) {
        failure = why;
        break;
      }
    }
  }
  // The monitor has written everything; the others are done or nearly so.
  stop_all(children, std::chrono::milliseconds(failure.empty() ? 5000 : 3000));
  close(pipe_fds[0]);
  clean_shared_memory();
  remove_stale_shm_files(run_started);
  g_interrupted = nullptr;
  signal(SIGINT, SIG_DFL);
  signal(SIGTERM, SIG_DFL);

  if (!failure.empty()) {
    std::cerr << "flockmap run: stopped: " << failure << "; every process was stopped. Logs in "
              << logs.string() << "\n";
    if (!bad_input) {
      // What the monitor had is written, marked incomplete: say so, and draw it.
      const nlohmann::json pm = read_metrics(out);
      if (pm.is_object() && pm.value("status", "") == "incomplete") {
        std::cerr << fmt::format(
            "flockmap run: what the swarm had is written, marked incomplete ({} of {} steps, "
            "coverage {:.3f}): {}\n",
            pm.value("steps_completed", 0LL), s.total_steps(),
            pm["coverage"].is_number() ? pm["coverage"].get<double>() : 0.0, out.string());
        if (!o.no_plots) {
          try {
            plot::plot_results(out);
          } catch (const std::exception& e) {
            std::cerr << "flockmap run: the pictures are not drawn: " << e.what() << "\n";
          }
        }
      } else {
        std::cerr << "flockmap run: the monitor left no results (it was lost)\n";
      }
    }
    if (bad_input) {
      std::ifstream log(logs / "monitor.log");
      for (std::string line; std::getline(log, line);) {
        if (line.find("bad input") != std::string::npos) std::cerr << line << "\n";
      }
      return kExitBadInput;
    }
    return kExitIncomplete;
  }
  std::ifstream mf(out / "metrics.json");
  nlohmann::json m;
  try {
    mf >> m;
  } catch (const std::exception& e) {
    std::cerr << "flockmap run: the monitor left no readable metrics.json: " << e.what() << "\n";
    return kExitIncomplete;
  }
  m["leader_restarts"] = leader_restarts;
  m["leader_losses"] = leader_losses;
  m["monitor_restarts"] = monitor_restarts;
  m["monitor_losses"] = monitor_losses;
  // Sums over the agents' stats: steps at which an agent's velocity was clamped to
  // agents.max_speed; member poses an agent went on without (local waiting), of all.
  // And the members an agent went on without that then answered and stayed
  // (AgentRunner::went_without): the run is not the lock-step one, though no one was lost.
  // And the peers the agents timed out on (the monitor's own are dds_timeouts).
  std::uint64_t clamps = 0, not_waited = 0, member_poses = 0, agent_timeouts = 0;
  nlohmann::json without = nlohmann::json::array();
  auto add = [](const nlohmann::json& st, const char* key, std::uint64_t& sum) {
    if (st.is_object() && st.contains(key) && st[key].is_number_unsigned()) {
      sum += st[key].get<std::uint64_t>();
    }
  };
  for (int i = 0; i < s.agents.count; ++i) {
    const nlohmann::json st = read_json_object(logs / fmt::format("agent-{}.stats.json", i));
    add(st, "speed_clamps", clamps);
    add(st, "poses_not_waited_for", not_waited);
    add(st, "member_poses", member_poses);
    add(st, "timeouts", agent_timeouts);
    if (st.is_object() && st.contains("went_without") && st["went_without"].is_array()) {
      for (const auto& w : st["went_without"]) {
        if (w.is_object() && w.contains("agent") && w["agent"].is_number_integer() &&
            w.contains("step") && w["step"].is_number_integer()) {
          without.push_back({{"agent", i}, {"without", w["agent"]}, {"step", w["step"]}});
        }
      }
    }
  }
  m["went_without"] = without;
  m["agent_timeouts"] = agent_timeouts;
  m["speed_clamps"] = clamps;
  m["poses_not_waited_for"] = not_waited;
  m["member_poses"] = member_poses;
  mf.close();
  {
    std::ofstream rewrite(out / "metrics.json");
    rewrite << m.dump(2) << "\n";
  }
  if (!o.quiet) {
    auto num = [&](const char* k) { return m[k].is_number() ? m[k].get<double>() : std::nan(""); };
    std::cout << fmt::format(
        "flockmap run: {} agent processes ({} informed), {} steps, weights {}\n"
        "  rmse {:.4f} (centralised {:.4f}), max error {:.4f}, coverage {:.3f}\n"
        "  tracking error {:.3f} mean; flock connected {:.1f}% of steps\n",
        s.agents.count, s.agents.informed, m["steps"].get<long long>(),
        m["weights"].get<std::string>(), num("rmse"), num("centralized_rmse"), num("max_abs_error"),
        num("coverage"), num("tracking_error_mean"), 100.0 * num("connected_fraction"));
    const auto& lost = m["lost_agents"];
    if (lost.empty()) {
      std::cout << "  no agent was lost\n";
    } else {
      for (const auto& l : lost) {
        std::cout << fmt::format(
            "  lost agent {} at step {}: {}\n", l["agent"].get<int>(),
            l["step"].is_null() ? std::string("?") : std::to_string(l["step"].get<long long>()),
            l["reason"].get<std::string>());
      }
      const auto& changes = m["informed_changes"];
      for (std::size_t i = 1; i < changes.size(); ++i) {
        std::cout << fmt::format("  informed agents from step {}: {}\n",
                                 changes[i]["step"].get<long long>(),
                                 changes[i]["informed"].dump());
      }
    }
    for (const auto& w : without) {
      std::cout << fmt::format(
          "  agent {} went on without agent {} at step {} (it timed out on it, and the other "
          "answered again): if they were neighbours then, this run is not the lock-step one, "
          "and its map not flockmap sim's\n",
          w["agent"].get<int>(), w["without"].get<int>(), w["step"].get<long long>());
    }
    if (leader_restarts > 0) {
      std::cout << fmt::format("  the leader was restarted {} time{} and resumed\n",
                               leader_restarts, leader_restarts == 1 ? "" : "s");
    }
    if (monitor_restarts > 0) {
      std::cout << fmt::format("  the monitor was restarted {} time{} and resumed from its "
                               "checkpoint\n",
                               monitor_restarts, monitor_restarts == 1 ? "" : "s");
    }
    std::cout << fmt::format("  {:.2f} s; results in {}\n", m["wall_seconds"].get<double>(),
                             out.string());
  }
  if (!o.no_plots) {
    try {
      plot::plot_results(out);
      if (!o.quiet)
        std::cout << "  pictures: " << fmt::format("{}", fmt::join(plot::kResultsPictures, ", "))
                  << " (.png, .svg)\n";
    } catch (const std::exception& e) {
      std::cerr << "flockmap run: the results are written, but the pictures are not: " << e.what()
                << "\n";
      return kExitIncomplete;
    }
  }
  return kExitOk;
}

}  // namespace

Action add_run_command(CLI::App& app) {
  auto opts = std::make_shared<RunOptions>();
  CLI::App* run =
      app.add_subcommand("run", "run the swarm as separate processes over DDS on this computer");
  add_scenario_options(*run, opts->scenario);
  add_dds_options(*run, opts->dds);
  run->add_option("--out", opts->out, "results folder (default: results/NAME-run-TIMESTAMP)");
  run->add_option("--http", opts->http, "serve the monitor's live view at ADDR:PORT");
  run->add_flag("--ros2", opts->ros2,
                "the monitor also publishes the map and the poses as ROS 2 topics "
                "(flockmap-monitor --ros2; ros2/README.md)");
  run->add_option("--http-token-file", opts->http_token_file,
                  "the live view answers only requests with the token in FILE (or set "
                  "FLOCKMAP_HTTP_TOKEN)");
  run->add_flag("--quiet", opts->quiet, "print nothing but errors");
  run->add_flag("--no-plots", opts->no_plots,
                "do not draw the pictures (flockmap plot DIR draws them later)");
  return [run, opts]() -> int {
    if (!run->parsed()) return -1;
    return run_swarm(*opts);
  };
}

}  // namespace flockmap::app
