// rtps_capture OUT_JSON [MAX_SECONDS]: counts the RTPS submessages sent over UDP on lo.
//
// Run it inside the benchmark's private network namespace (scripts/netns-run), beside DDS
// processes that send over UDP (flockmap's `peers` profile, the floor's `-t udp`): shared
// memory cannot be captured. It reads every frame on lo with an AF_PACKET socket (no tcpdump;
// on lo each frame is seen once), in batches (recvmmsg) and at a raised priority so that it
// keeps up with the processes it measures, until SIGTERM or MAX_SECONDS (default 600). Then
// it writes OUT_JSON:
//   packets, bytes   UDP datagrams that hold an RTPS message, and their UDP payload bytes
//   user, builtin    submessage counts by kind (data, data_frag, heartbeat, acknack, gap,
//                    nack_frag, heartbeat_frag), split by whether the writer's entity is a user
//                    one or a builtin one (discovery, liveliness): an entity id whose kind byte
//                    has both top bits set is builtin (RTPS 2.3, 9.3.1.2)
//   info             submessages without an entity of their own (info_ts, info_dst, vendor...)
//   dropped          frames the kernel dropped because this reader fell behind (if not 0, the
//                    counts are low by about that many packets)
// Built by bench/rtps_messages.sh (g++, no flockmap code). Measures; asserts nothing.
#include <arpa/inet.h>
#include <linux/if_ether.h>
#include <linux/if_packet.h>
#include <net/if.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <string>
#include <vector>

namespace {

std::atomic<bool> g_stop{false};
void on_term(int) { g_stop = true; }

std::string kind_of(std::uint8_t id) {
  switch (id) {
    case 0x15: return "data";
    case 0x16: return "data_frag";
    case 0x07: return "heartbeat";
    case 0x06: return "acknack";
    case 0x08: return "gap";
    case 0x12: return "nack_frag";
    case 0x13: return "heartbeat_frag";
    case 0x09: return "info_ts";
    case 0x0e: return "info_dst";
    case 0x01: return "pad";
    default: {
      char b[16];
      std::snprintf(b, sizeof b, "id_%02x", id);
      return b;
    }
  }
}

// Where the writer's entity id sits in a submessage's body, or -1 (no entity).
int writer_at(std::uint8_t id) {
  switch (id) {
    case 0x15: case 0x16: return 8;
    case 0x07: case 0x06: case 0x08: case 0x12: case 0x13: return 4;
    default: return -1;
  }
}

struct Counts {
  std::uint64_t packets = 0, bytes = 0;
  // [side][submessage id]; side 0 user, 1 builtin, 2 info
  std::uint64_t by[3][256] = {};
};

void parse(const std::uint8_t* msg, std::size_t len, Counts& c) {
  std::size_t at = 20;  // "RTPS", version, vendor, guid prefix
  while (at + 4 <= len) {
    const std::uint8_t id = msg[at], flags = msg[at + 1];
    const std::uint16_t length = (flags & 1) ? static_cast<std::uint16_t>(msg[at + 2] | msg[at + 3] << 8)
                                             : static_cast<std::uint16_t>(msg[at + 2] << 8 | msg[at + 3]);
    const std::size_t body = at + 4;
    const int w = writer_at(id);
    int side = 2;
    if (w >= 0 && body + static_cast<std::size_t>(w) + 4 <= len) {
      side = (msg[body + static_cast<std::size_t>(w) + 3] & 0xc0) == 0xc0 ? 1 : 0;
    }
    ++c.by[side][id];
    if (length == 0 && id != 0x01 && id != 0x0c) break;  // the last one runs to the end
    at = body + length;
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: rtps_capture OUT_JSON [MAX_SECONDS]\n");
    return 2;
  }
  const std::string out = argv[1];
  const double max_seconds = argc > 2 ? std::atof(argv[2]) : 600.0;
  std::signal(SIGTERM, on_term);
  std::signal(SIGINT, on_term);
  setpriority(PRIO_PROCESS, 0, -10);  // root only; harmless otherwise

  const int s = socket(AF_PACKET, SOCK_RAW, htons(ETH_P_IP));
  if (s < 0) {
    std::perror("rtps_capture: socket (needs root or CAP_NET_RAW)");
    return 1;
  }
  int size = 256 << 20;
  if (setsockopt(s, SOL_SOCKET, SO_RCVBUFFORCE, &size, sizeof size) != 0) {
    setsockopt(s, SOL_SOCKET, SO_RCVBUF, &size, sizeof size);
  }
  sockaddr_ll addr{};
  addr.sll_family = AF_PACKET;
  addr.sll_protocol = htons(ETH_P_IP);
  addr.sll_ifindex = static_cast<int>(if_nametoindex("lo"));
  if (bind(s, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    std::perror("rtps_capture: bind lo");
    return 1;
  }
  timeval tv{0, 100000};
  setsockopt(s, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  { std::ofstream(out + ".ready"); }

  constexpr int kBatch = 64;
  constexpr std::size_t kFrame = 65536;
  std::vector<std::uint8_t> buffers(kBatch * kFrame);
  std::vector<iovec> iov(kBatch);
  std::vector<mmsghdr> msgs(kBatch);
  for (int i = 0; i < kBatch; ++i) {
    iov[static_cast<std::size_t>(i)] = {buffers.data() + static_cast<std::size_t>(i) * kFrame, kFrame};
    msgs[static_cast<std::size_t>(i)].msg_hdr = {};
    msgs[static_cast<std::size_t>(i)].msg_hdr.msg_iov = &iov[static_cast<std::size_t>(i)];
    msgs[static_cast<std::size_t>(i)].msg_hdr.msg_iovlen = 1;
  }
  Counts c;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(max_seconds);
  while (!g_stop && std::chrono::steady_clock::now() < end) {
    const int n = recvmmsg(s, msgs.data(), kBatch, MSG_WAITFORONE, nullptr);
    for (int i = 0; i < n; ++i) {
      const std::uint8_t* f = buffers.data() + static_cast<std::size_t>(i) * kFrame;
      const std::size_t len = msgs[static_cast<std::size_t>(i)].msg_len;
      if (len < 14 + 20 + 8 + 20) continue;
      const std::uint8_t* ip = f + 14;
      if (ip[9] != 17) continue;  // UDP
      const std::size_t ihl = static_cast<std::size_t>(ip[0] & 0x0f) * 4;
      if (14 + ihl + 8 + 20 > len) continue;
      const std::uint8_t* rtps = ip + ihl + 8;
      const std::size_t rlen = len - 14 - ihl - 8;
      if (std::memcmp(rtps, "RTPS", 4) != 0) continue;
      ++c.packets;
      c.bytes += rlen;
      parse(rtps, rlen, c);
    }
  }
  tpacket_stats st{};
  socklen_t sl = sizeof st;
  getsockopt(s, SOL_PACKET, PACKET_STATISTICS, &st, &sl);
  close(s);

  std::ofstream j(out);
  j << "{\"packets\": " << c.packets << ", \"bytes\": " << c.bytes;
  const char* sides[3] = {"user", "builtin", "info"};
  for (int side = 0; side < 3; ++side) {
    j << ", \"" << sides[side] << "\": {";
    bool first = true;
    for (int id = 0; id < 256; ++id) {
      if (c.by[side][id] == 0) continue;
      j << (first ? "" : ", ") << '"' << kind_of(static_cast<std::uint8_t>(id)) << "\": " << c.by[side][id];
      first = false;
    }
    j << "}";
  }
  j << ", \"dropped\": " << st.tp_drops << "}\n";
  return 0;
}
