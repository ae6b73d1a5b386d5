// flockmap-link-delay: holds every packet of an NFQUEUE queue for a fixed time, then lets it
// go (NF_ACCEPT), in arrival order. The delay half of scripts/link-emu (this kernel has no
// sch_netem): an iptables rule `-j NFQUEUE --queue-num N` sends a link's packets here.
//
// usage: flockmap-link-delay --queue N --delay MS [--queue-len PACKETS] [--ready FILE]
// Runs until SIGTERM/SIGINT; then releases what it holds and prints, on stdout, one line:
// "held P packets, max backlog B, lost L (netlink overruns)". --ready FILE: created once the
// queue is bound (scripts/link-emu waits for it before it adds the rule).
#include <arpa/inet.h>
#include <libnetfilter_queue/libnetfilter_queue.h>
#include <linux/netfilter.h>
#include <poll.h>
#include <sched.h>
#include <sys/socket.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <string>

namespace {

using Clock = std::chrono::steady_clock;

struct Held {
  std::uint32_t id;
  Clock::time_point due;
};

struct State {
  std::deque<Held> held;
  Clock::duration delay{};
  unsigned long long total = 0, lost = 0;
  double late_sum_ms = 0.0, late_max_ms = 0.0;  // how much later than due packets were let go
  std::size_t max_backlog = 0;
};

volatile std::sig_atomic_t stop = 0;
void on_signal(int) { stop = 1; }

int on_packet(nfq_q_handle*, nfgenmsg*, nfq_data* nfa, void* data) {
  auto* s = static_cast<State*>(data);
  const nfqnl_msg_packet_hdr* ph = nfq_get_msg_packet_hdr(nfa);
  if (ph == nullptr) return 0;
  s->held.push_back({ntohl(ph->packet_id), Clock::now() + s->delay});
  ++s->total;
  if (s->held.size() > s->max_backlog) s->max_backlog = s->held.size();
  return 0;
}

// Every packet due by `now` (all of them with `all`): one batch verdict for the ids up to the
// last one due (the kernel numbers a queue's packets in arrival order).
void release(nfq_q_handle* qh, State& s, Clock::time_point now, bool all) {
  std::uint32_t last = 0;
  bool any = false;
  while (!s.held.empty() && (all || s.held.front().due <= now)) {
    last = s.held.front().id;
    const double late = std::chrono::duration<double, std::milli>(now - s.held.front().due).count();
    s.late_sum_ms += std::max(0.0, late);
    s.late_max_ms = std::max(s.late_max_ms, late);
    any = true;
    s.held.pop_front();
  }
  if (any) nfq_set_verdict_batch(qh, last, NF_ACCEPT);
}

[[noreturn]] void usage(const char* why) {
  std::fprintf(stderr,
               "flockmap-link-delay: %s\nusage: flockmap-link-delay --queue N --delay MS "
               "[--queue-len PACKETS] [--ready FILE]\n",
               why);
  std::exit(2);
}

long number(const char* opt, const char* s, long lo, long hi) {
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(s, &end, 10);
  if (errno != 0 || end == s || *end != '\0' || v < lo || v > hi) {
    usage((std::string(opt) + ": '" + s + "' is not a whole number from " + std::to_string(lo) +
           " to " + std::to_string(hi))
              .c_str());
  }
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  long queue = -1, delay_ms = -1, queue_len = 100000;
  std::string ready;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) usage((a + " needs a value").c_str());
    const char* v = argv[++i];
    if (a == "--queue") {
      queue = number("--queue", v, 0, 65535);
    } else if (a == "--delay") {
      delay_ms = number("--delay", v, 0, 60000);
    } else if (a == "--queue-len") {
      queue_len = number("--queue-len", v, 1, 10000000);
    } else if (a == "--ready") {
      ready = v;
    } else {
      usage(("unknown option " + a).c_str());
    }
  }
  if (queue < 0 || delay_ms < 0) usage("--queue and --delay are required");

  State s;
  s.delay = std::chrono::milliseconds(delay_ms);
  nfq_handle* h = nfq_open();
  if (h == nullptr) {
    std::fprintf(stderr, "flockmap-link-delay: nfq_open: %s (needs CAP_NET_ADMIN)\n",
                 std::strerror(errno));
    return 1;
  }
  nfq_q_handle* qh = nfq_create_queue(h, static_cast<std::uint16_t>(queue), &on_packet, &s);
  if (qh == nullptr) {
    std::fprintf(stderr, "flockmap-link-delay: cannot bind queue %ld: %s (another listener?)\n",
                 queue, std::strerror(errno));
    nfq_close(h);
    return 1;
  }
  // Only the packet's id is needed: no payload copied to user space.
  if (nfq_set_mode(qh, NFQNL_COPY_META, 0) < 0 ||
      nfq_set_queue_maxlen(qh, static_cast<std::uint32_t>(queue_len)) < 0) {
    std::fprintf(stderr, "flockmap-link-delay: cannot configure queue %ld: %s\n", queue,
                 std::strerror(errno));
    return 1;
  }
  nfnl_rcvbufsiz(nfq_nfnlh(h), 16 << 20);
  // A packet is let go when it is due, not when a busy machine next runs us: real-time
  // priority where we may have it (else the delay grows by the scheduler's latency).
  sched_param prio{};
  prio.sched_priority = 10;
  if (sched_setscheduler(0, SCHED_FIFO, &prio) != 0) {
    std::fprintf(stderr, "flockmap-link-delay: no real-time priority (%s): delays grow under load\n",
                 std::strerror(errno));
  }
  const int fd = nfq_fd(h);

  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
  if (!ready.empty()) {
    if (std::FILE* f = std::fopen(ready.c_str(), "w")) {
      std::fclose(f);
    } else {
      std::fprintf(stderr, "flockmap-link-delay: cannot create %s\n", ready.c_str());
      return 1;
    }
  }

  static char buf[1 << 16];
  while (!stop) {
    timespec wait{};
    timespec* timeout = nullptr;  // none: nothing held
    if (!s.held.empty()) {
      const auto ns = std::max<long long>(
          0, std::chrono::duration_cast<std::chrono::nanoseconds>(s.held.front().due - Clock::now())
                 .count());
      wait.tv_sec = static_cast<time_t>(ns / 1000000000);
      wait.tv_nsec = static_cast<long>(ns % 1000000000);
      timeout = &wait;
    }
    pollfd p{fd, POLLIN, 0};
    const int r = ppoll(&p, 1, timeout, nullptr);
    if (r < 0 && errno != EINTR) {
      std::perror("flockmap-link-delay: ppoll");
      break;
    }
    if (r > 0) {
      for (;;) {
        const ssize_t n = recv(fd, buf, sizeof buf, MSG_DONTWAIT);
        if (n > 0) {
          nfq_handle_packet(h, buf, static_cast<int>(n));
        } else if (n < 0 && errno == ENOBUFS) {
          ++s.lost;  // the kernel could not hand us some packets: it dropped them
        } else {
          break;
        }
      }
    }
    release(qh, s, Clock::now(), false);
  }
  release(qh, s, Clock::now(), true);
  std::printf(
      "held %llu packets, max backlog %zu, let go %.3f ms late on average (at most %.3f), lost %llu "
      "(netlink overruns)\n",
      s.total, s.max_backlog, s.total > 0 ? s.late_sum_ms / static_cast<double>(s.total) : 0.0,
      s.late_max_ms, s.lost);
  nfq_destroy_queue(qh);
  nfq_close(h);
  return 0;
}
