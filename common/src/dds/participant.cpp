#include "flockmap/dds/participant.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/file.h>
#include <sys/inotify.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <climits>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPFinder.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

#include <spdlog/spdlog.h>

#include "flockmap.h"
#include "flockmap/dds/convert.hpp"

namespace flockmap::dds {

namespace fdds = eprosima::fastdds::dds;
namespace frtps = eprosima::fastrtps::rtps;

namespace {

bool is_ipv4(const std::string& s) {
  in_addr a{};
  return inet_pton(AF_INET, s.c_str(), &a) == 1;
}

frtps::Locator_t udp_locator(const std::string& address, std::uint32_t port) {
  frtps::Locator_t l;
  l.kind = LOCATOR_KIND_UDPv4;
  frtps::IPLocator::setIPv4(l, address);
  l.port = port;
  return l;
}

bool split_host_port(const std::string& s, std::string& host, std::uint32_t& port) {
  const auto colon = s.rfind(':');
  if (colon == std::string::npos) return false;
  host = s.substr(0, colon);
  try {
    std::size_t used = 0;
    const unsigned long p = std::stoul(s.substr(colon + 1), &used);
    if (used != s.size() - colon - 1 || p == 0 || p > 65535) return false;
    port = static_cast<std::uint32_t>(p);
  } catch (const std::exception&) {
    return false;
  }
  return is_ipv4(host);
}

// Fast DDS's well-known ports (RTPS 9.6.1.1 defaults): PB + DG * domain + d3 + PG * id.
constexpr int kPortBase = 7400, kDomainGain = 250, kParticipantGain = 2, kUserUnicast = 11;
constexpr int kMaxParticipantId = 119;  // the ids whose ports stay within the domain's range

// restrict_mode(PATH): PATH (a file of /dev/shm) made 0600 if this user owns it and others
// may read it; true if it was changed.
bool restrict_mode(const char* path) {
  struct stat st {};
  if (::stat(path, &st) != 0 || st.st_uid != ::geteuid() || (st.st_mode & 077) == 0) return false;
  return ::chmod(path, st.st_mode & 0700) == 0;
}

// Fast DDS 2.9 creates its shared-memory segments and port files mode 0644 whatever the umask
// (boost.interprocess sets the mode it is given after creating them). Under --secure what they
// hold is the RTPS message after protection (encrypted), and this takes the rest from other
// local users too: every fastrtps_ file of /dev/shm that this user owns becomes 0600. Every
// process of a local swarm runs as one user, so they still open each other's. Returns how many
// files were changed.
int restrict_shared_memory() {
  namespace fs = std::filesystem;
  int changed = 0;
  std::error_code ec;
  for (const auto& f : fs::directory_iterator("/dev/shm", ec)) {
    const std::string name = f.path().filename().string();
    if (name.rfind("fastrtps_", 0) == 0 && restrict_mode(f.path().c_str())) ++changed;
  }
  return changed;
}

// Keeps this user's fastrtps_ files of /dev/shm readable by this user alone from the moment
// they are made, for the life of the process: Fast DDS makes a participant's segment and ports
// inside create_participant, long before restrict_shared_memory could run after it (a scan
// of the secure run saw a segment still 0644 there), and a peer's port whenever it first
// writes to a gone peer's. An inotify watch on /dev/shm reports each file as it is made and
// each change of mode (boost.interprocess sets its mode again after making it: a chmod that
// lands between the two is undone, and the second event redoes it). Started, once, before
// the first secure participant is made.
class ShmGuard {
 public:
  static void start() {
    static std::once_flag once;
    std::call_once(once, [] { static ShmGuard guard; });
  }
  ShmGuard(const ShmGuard&) = delete;
  ShmGuard& operator=(const ShmGuard&) = delete;
  ~ShmGuard() {
    if (thread_.joinable()) {
      const std::uint64_t one = 1;
      [[maybe_unused]] const ssize_t written = ::write(stop_, &one, sizeof one);
      thread_.join();
    }
    if (inotify_ >= 0) ::close(inotify_);
    if (stop_ >= 0) ::close(stop_);
  }

 private:
  ShmGuard() {
    inotify_ = ::inotify_init1(IN_CLOEXEC | IN_NONBLOCK);
    stop_ = ::eventfd(0, EFD_CLOEXEC);
    if (inotify_ < 0 || stop_ < 0 ||
        ::inotify_add_watch(inotify_, "/dev/shm", IN_CREATE | IN_ATTRIB) < 0) {
      spdlog::warn("cannot watch /dev/shm ({}): this process's shared-memory files stay "
                   "readable by other local users until its participant is made",
                   std::strerror(errno));
      return;
    }
    thread_ = std::thread([this] { run(); });
  }

  void run() {
    alignas(inotify_event) char buf[16 * (sizeof(inotify_event) + NAME_MAX + 1)];
    pollfd fds[2] = {{inotify_, POLLIN, 0}, {stop_, POLLIN, 0}};
    while (true) {
      if (::poll(fds, 2, -1) < 0 && errno != EINTR) return;
      if (fds[1].revents != 0) return;
      if ((fds[0].revents & POLLIN) == 0) continue;
      const ssize_t n = ::read(inotify_, buf, sizeof buf);
      for (ssize_t at = 0; n > 0 && at < n;) {
        const auto* e = reinterpret_cast<const inotify_event*>(buf + at);
        at += static_cast<ssize_t>(sizeof(inotify_event) + e->len);
        if (e->len == 0 || std::strncmp(e->name, "fastrtps_", 9) != 0) continue;
        restrict_mode(("/dev/shm/" + std::string(e->name)).c_str());
      }
    }
  }

  int inotify_ = -1;
  int stop_ = -1;
  std::thread thread_;
};

constexpr std::uint32_t kReceiveBuffer = 4u << 20;

// Once per process: what the kernel will grant a socket's receive buffer, if less than
// kReceiveBuffer (a secure swarm of 20 on one computer may then not start: see above).
void warn_if_receive_buffer_capped() {
  static std::once_flag once;
  std::call_once(once, [] {
    std::FILE* f = std::fopen("/proc/sys/net/core/rmem_max", "r");
    if (f == nullptr) return;
    unsigned long max = 0;
    const bool read = std::fscanf(f, "%lu", &max) == 1;
    std::fclose(f);
    if (read && max < kReceiveBuffer) {
      spdlog::warn("net.core.rmem_max is {} bytes: DDS sockets get that, not {} bytes; a "
                   "secure swarm of 20 or more processes on one computer may lose handshake "
                   "messages at start-up (sysctl -w net.core.rmem_max={}; README, \"Secure "
                   "swarm\")",
                   max, kReceiveBuffer, kReceiveBuffer);
    }
  });
}

}  // namespace

int fresh_participant_id(int domain, const std::string& shm_dir) {
  for (int id = 0; id <= kMaxParticipantId; ++id) {
    const std::string port =
        std::to_string(kPortBase + kDomainGain * domain + kUserUnicast + kParticipantGain * id);
    bool used = false;
    for (const std::string& f : {"fastrtps_port" + port, "fastrtps_port" + port + "_el",
                                 "sem.fastrtps_port" + port + "_mutex"}) {
      std::error_code ec;
      if (std::filesystem::exists(std::filesystem::path(shm_dir) / f, ec)) used = true;
    }
    if (used) continue;
    // Processes started together look before any has made its port, and would all take the
    // same id (Fast DDS then moves the later ones' ports up, onto the ports of the ids the
    // processes after them take: 9 "Failed init_port" errors and a port reset as a zombie
    // while its process was starting, in 100-agent starts here). So an id is also claimed:
    // an exclusive lock on a file of its own, held for the life of the process; the kernel
    // lets go of it when the process dies, whatever way, and the port's files then keep the
    // id from being taken again until they are cleaned up.
    const std::string claim = (std::filesystem::path(shm_dir) / ("flockmap_claim_port" + port)).string();
    const int fd = ::open(claim.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) {
      spdlog::warn("cannot claim DDS participant id {} ({}: {}); taking it unclaimed", id, claim,
                   std::strerror(errno));
      return id;
    }
    // Taken if a live process holds the lock, or if the file was removed (by `flockmap run`'s
    // clean-up) between the open and the lock: then the lock is on a file no one else sees.
    struct stat held_file {}, named_file {};
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0 || ::fstat(fd, &held_file) != 0 ||
        ::stat(claim.c_str(), &named_file) != 0 || held_file.st_ino != named_file.st_ino ||
        held_file.st_dev != named_file.st_dev) {
      ::close(fd);
      continue;
    }
    static std::mutex held_mutex;
    static std::vector<int> held;  // never closed: the claim lasts as long as the process
    std::lock_guard<std::mutex> lock(held_mutex);
    held.push_back(fd);
    return id;
  }
  return -1;
}

namespace {

eprosima::fastrtps::Duration_t seconds(double s) {
  const auto whole = static_cast<std::int32_t>(s);
  return eprosima::fastrtps::Duration_t(whole, static_cast<std::uint32_t>((s - whole) * 1e9));
}

}  // namespace

namespace {

bool is_loopback(const std::string& ipv4) { return ipv4.rfind("127.", 0) == 0; }

// What Fast DDS would announce now: an IPv4 address of a running interface but loopback
// (IPFinder lists the running interfaces only: measured, a veth without carrier is absent).
std::string announced_address() {
  std::vector<frtps::IPFinder::info_IP> ips;
  if (!frtps::IPFinder::getIPs(&ips, false)) return "";
  for (const auto& ip : ips) {
    if (ip.type == frtps::IPFinder::IP4 && !is_loopback(ip.name)) return ip.name;
  }
  return "";
}

// The three builtin plugins of DDS Security with the files of participant `name`
// (docs/SECURITY.md). Checked first: Fast DDS would only return a null participant.
void add_security(fdds::DomainParticipantQos& qos, const std::string& dir,
                  const std::string& name) {
  if (const std::string why = check_secure_files(dir, name); !why.empty()) {
    throw std::runtime_error("--secure: " + why);
  }
  const SecureFiles f = secure_files(dir, name);
  auto uri = [](const std::string& path) {
    return "file://" + std::filesystem::absolute(path).string();
  };
  auto& props = qos.properties().properties();
  props.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
  props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", uri(f.identity_ca));
  props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", uri(f.cert));
  props.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", uri(f.key));
  // A certificate revocation list, if the set has one (a retired robot's certificate).
  const std::string crl = (std::filesystem::path(dir) / "identity_crl.pem").string();
  std::error_code ec;
  if (std::filesystem::is_regular_file(crl, ec)) {
    props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_crl", uri(crl));
  }
  props.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
  props.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca",
                     uri(f.permissions_ca));
  props.emplace_back("dds.sec.access.builtin.Access-Permissions.governance", uri(f.governance));
  props.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions", uri(f.permissions));
  props.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

}  // namespace

std::string wait_for_network(const DdsOptions& o) {
  std::vector<std::string> remote;
  if (o.profile == "peers") {
    for (const auto& p : o.peers) {
      if (!is_loopback(p)) remote.push_back(p);
    }
  } else if (o.profile == "server") {
    const std::string host = o.server.substr(0, o.server.rfind(':'));
    if (!is_loopback(host)) remote.push_back(host);
  }
  if (remote.empty() || o.network_wait_seconds <= 0.0 || !announced_address().empty()) return "";
  spdlog::info("waiting for a network interface with an IPv4 address (up, with its link) "
               "before joining DDS domain {}: a participant created now would announce "
               "127.0.0.1 only and reach no other host",
               o.domain);
  const auto start = std::chrono::steady_clock::now();
  const auto limit = std::chrono::duration<double>(o.network_wait_seconds);
  while (std::chrono::steady_clock::now() - start < limit) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (const std::string a = announced_address(); !a.empty()) {
      spdlog::info("network interface up: {} (after {:.1f} s)", a,
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
      return "";
    }
  }
  char secs[32];
  std::snprintf(secs, sizeof secs, "%g", o.network_wait_seconds);
  return std::string("--profile ") + o.profile + ": no network interface came up with an IPv4 " +
         "address within " + secs + " s (--startup-timeout); only loopback is up, and " +
         remote.front() + " cannot be reached from it";
}

std::string validate(const DdsOptions& o) {
  if (o.domain < 0 || o.domain > 232) return "--domain must be 0 to 232";
  if (o.profile == "localhost") return "";
  if (o.profile == "peers") {
    if (o.peers.empty()) return "--profile peers needs --peers HOST[,HOST...]";
    for (const auto& p : o.peers) {
      if (!is_ipv4(p)) return "--peers: '" + p + "' is not an IPv4 address";
    }
    return "";
  }
  if (o.profile == "server") {
    std::string host;
    std::uint32_t port = 0;
    if (!split_host_port(o.server, host, port)) {
      return "--profile server needs --server IPV4:PORT, got '" + o.server + "'";
    }
    return "";
  }
  if (o.profile.empty()) return "--profile is empty";
  return "";  // an XML file: Fast DDS checks it when it loads
}

fdds::DomainParticipant* create_participant(const DdsOptions& o, const std::string& name,
                                            fdds::DomainParticipantListener* listener) {
  if (const std::string why = validate(o); !why.empty()) throw std::runtime_error(why);
  if (const std::string why = wait_for_network(o); !why.empty()) throw std::runtime_error(why);
  auto* factory = fdds::DomainParticipantFactory::get_instance();

  fdds::DomainParticipantQos qos;
  const bool own_xml = o.profile != "localhost" && o.profile != "peers" && o.profile != "server";
  if (own_xml) {
    if (factory->load_XML_profiles_file(o.profile) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error(o.profile + ": not a loadable Fast DDS XML profile file");
    }
    qos = factory->get_default_participant_qos();
  } else {
    qos.transport().use_builtin_transports = false;
    int participant_id = -1;  // Fast DDS's choice
    if (o.profile == "localhost") {
      // Shared memory only where every peer is on this computer; across hosts it cannot
      // help, and on hosts that share one kernel (containers, network namespaces) it would
      // bypass the network being configured.
      //
      // Fast DDS 2.9.1 gives every process participant id 0 and moves its ports up until
      // they are free, and it takes over the shared-memory port of a process that died: it
      // unlinks that segment and creates it again. The peers that wrote to the dead process
      // keep the old segment mapped (2.9.1 never drops a cached output port; fixed upstream
      // in 2.9.2, eProsima/Fast-DDS#3712), so nothing they send the new process arrives:
      // measured here, a monitor restarted after the swarm went quiet received not one
      // sample. So a process takes the lowest id whose port has left no trace in /dev/shm
      // (a run cleans its segments when it ends).
      participant_id = fresh_participant_id(o.domain, "/dev/shm");
      auto shm = std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>();
      if (o.shm_segment_size > 0) shm->segment_size(o.shm_segment_size);
      // A port whose listener has not run for this long is taken for a dead process's: its
      // senders mark it broken and never write to it again, and the next one to open it
      // deletes it and makes it anew, while its owner listens on the old one. Fast DDS's 1 s
      // is less than a starved process waits for the CPU: measured, 100 agents on 2 cores
      // (load 85 to 125), 24 s in an agent found the leader's port "NOT Healthy" and removed
      // it, and in the minutes after, 1,039 sends to ports marked broken failed and 6 agents
      // aborted (a boost interprocess mutex timeout thrown inside Fast DDS). A dead peer is
      // the lease's to find, not the port's: the lease, at most 10 s (a sender that opens a
      // port waits up to a third of this for its listener's sign of life).
      shm->healthy_check_timeout_ms(static_cast<std::uint32_t>(
          std::clamp(o.lease_seconds * 1000.0, 1000.0, 10000.0)));
      qos.transport().user_transports.push_back(shm);
    }
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    // Room for the burst of discovery and authentication messages of many processes started
    // at once. With the kernel's default size (212,992 bytes), every one of 5 secure starts of
    // 20 agents here left handshakes unfinished (a final message lost, which Fast DDS 2.9 does
    // not resend: a pair that never hears each other); with 4 MiB, none of 5 (load 31 to 40).
    // The kernel grants at most net.core.rmem_max (README, "Secure swarm"; docs/SECURITY.md).
    udp->receiveBufferSize = kReceiveBuffer;
    if (!o.secure.empty()) warn_if_receive_buffer_capped();
    auto& builtin = qos.wire_protocol().builtin;
    builtin.discovery_config.leaseDuration = seconds(o.lease_seconds);
    builtin.discovery_config.leaseDuration_announcementperiod = seconds(o.lease_seconds / 4.0);
    builtin.initialPeersList.clear();
    builtin.metatrafficMulticastLocatorList.clear();
    builtin.metatrafficUnicastLocatorList.clear();
    if (o.profile == "localhost") {
      // Everything on 127.0.0.1: a custom metatraffic unicast locator turns off the default
      // multicast discovery; initial peers probe the well-known ports of every local
      // participant id up to the expected number of processes.
      udp->interfaceWhiteList.emplace_back("127.0.0.1");
      builtin.metatrafficUnicastLocatorList.push_back(udp_locator("127.0.0.1", 0));
      builtin.initialPeersList.push_back(udp_locator("127.0.0.1", 0));
      builtin.discovery_config.initial_announcements.count = 5;
      // No default unicast locator of our own: with the list empty, user data goes over
      // shared memory between processes of this computer (and UDP on 127.0.0.1 otherwise);
      // a UDP locator here would send everything over UDP loopback.
    } else if (o.profile == "peers") {
      builtin.metatrafficUnicastLocatorList.push_back(udp_locator("0.0.0.0", 0));
      for (const auto& host : o.peers) builtin.initialPeersList.push_back(udp_locator(host, 0));
      builtin.initialPeersList.push_back(udp_locator("127.0.0.1", 0));
    } else {  // server
      std::string host;
      std::uint32_t port = 0;
      split_host_port(o.server, host, port);
      builtin.discovery_config.discoveryProtocol = frtps::DiscoveryProtocol_t::CLIENT;
      // Our own metatraffic unicast locator, as for peers: with both metatraffic lists empty
      // Fast DDS adds its defaults, which include multicast 239.255.0.1 (the client would join
      // that group on every interface and listen on the SPDP multicast port).
      builtin.metatrafficUnicastLocatorList.push_back(udp_locator("0.0.0.0", 0));
      frtps::RemoteServerAttributes server;
      frtps::get_server_client_default_guidPrefix(0,
                                                  server.guidPrefix);  // `fastdds discovery -i 0`
      server.metatrafficUnicastLocatorList.push_back(udp_locator(host, port));
      builtin.discovery_config.m_DiscoveryServers.push_back(server);
    }
    // Unicast discovery probes the ports of the ids from 0 up: beyond our own too, for
    // the processes that come after us.
    udp->maxInitialPeersRange =
        static_cast<std::uint32_t>(std::max(4, o.participants + 4 + std::max(0, participant_id)));
    qos.transport().user_transports.push_back(udp);
    qos.wire_protocol().participant_id = participant_id;
  }
  qos.name(name);
  if (o.ignore_own_process) {
    qos.wire_protocol().builtin.discovery_config.ignoreParticipantFlags =
        frtps::ParticipantFilteringFlags::FILTER_SAME_PROCESS;
  }
  if (!o.secure.empty()) {
    add_security(qos, o.secure, o.secure_identity.empty() ? name : o.secure_identity);
  }

  if (o.scenario_hash != 0) {
    const std::string data = participant_user_data(wire::PROTOCOL_VERSION, o.scenario_hash);
    qos.user_data().data_vec(std::vector<eprosima::fastrtps::rtps::octet>(data.begin(), data.end()));
  }
  const bool restrict_shm = !o.secure.empty() && !own_xml && o.profile == "localhost";
  if (restrict_shm) ShmGuard::start();
  auto* p = factory->create_participant(static_cast<fdds::DomainId_t>(o.domain), qos, listener,
                                        fdds::StatusMask::none());
  if (p == nullptr && !o.secure.empty()) {
    throw std::runtime_error("DDS Security refused the participant " + name + " (certificates in " +
                             o.secure + "; Fast DDS's own message is above)");
  }
  if (p == nullptr) {
    throw std::runtime_error("could not create the DDS participant (profile " + o.profile +
                             ", domain " + std::to_string(o.domain) + ")");
  }
  // ShmGuard took this participant's segment and ports as they were made, and takes the
  // ports it makes later (a gone peer's); this takes what this user's processes made before.
  if (restrict_shm) restrict_shared_memory();
  return p;
}

void destroy_participant(fdds::DomainParticipant* p) {
  if (p == nullptr) return;
  p->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(p);
}

}  // namespace flockmap::dds
