#pragma once

#include <cstdint>

#include <string>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>

namespace flockmap::dds {

/// How a process finds its peers (SYSTEM.md). Every profile but a user's own XML keeps
/// multicast off.
struct DdsOptions {
  /// localhost (default): shared memory + UDPv4 on 127.0.0.1 only, unicast discovery on
  ///   127.0.0.1; nothing leaves this computer.
  /// peers: UDPv4 only, unicast discovery to the hosts in `peers` (and 127.0.0.1).
  /// server: UDPv4 only, a Fast DDS discovery server (`fastdds discovery -i 0`) at `server`.
  /// Anything else is the path of a Fast DDS XML profile file whose default participant
  /// profile is used as it is.
  std::string profile = "localhost";
  std::vector<std::string> peers;  ///< IPv4 addresses for `peers`
  std::string server;              ///< HOST:PORT for `server`
  int domain = 0;
  /// Processes expected on one host: sizes the unicast discovery port range.
  int participants = 16;
  /// Shared-memory segment size in bytes (0: Fast DDS's default).
  std::uint32_t shm_segment_size = 0;
  /// Participant lease: a peer silent this long is dropped (kill -9 is noticed this way).
  double lease_seconds = 4.0;
  /// How often a reliable writer heartbeats a reader that has not acknowledged a sample
  /// (every sample also carries one): the longest a lost sample waits for its repair when
  /// nothing else follows it, and, when readers answer late, how often they are asked again.
  double heartbeat_seconds = 0.020;
  /// This process's resolved scenario (scenario_hash(), convert.hpp), announced with the protocol version
  /// in the participant's user data; 0: none (a tool).
  std::uint64_t scenario_hash = 0;
  /// peers and server: how long to wait, before creating the participant, for a network
  /// interface that is up with an IPv4 address (see wait_for_network); 0: do not wait.
  double network_wait_seconds = 0.0;
  /// DDS Security (docs/SECURITY.md): the folder of a certificate set (scripts/make-certs.sh),
  /// empty for none. A participant named NAME uses DIR/NAME.cert.pem, DIR/NAME.key.pem and
  /// DIR/NAME.permissions.p7s, with DIR/identity_ca.pem, DIR/permissions_ca.pem and
  /// DIR/governance.p7s. Under it shared memory is off (UDP on 127.0.0.1 for localhost), every
  /// writer is in the partition of its process's name and every reader reads all partitions.
  std::string secure;
  /// Under `secure`: whose certificate to use, if not the participant's name (a test tool
  /// with an agent's certificate under a name of its own).
  std::string secure_identity;
  /// The participant ignores the other participants of its own process (Fast DDS's
  /// FILTER_SAME_PROCESS): one made anew (DdsBus::reopen) next to one that is wedged, which
  /// it would otherwise discover, its writers then delivering into that one's locked readers
  /// on the caller's thread (measured: the owner's thread hung creating a reader).
  bool ignore_own_process = false;
};

/// peers and server profiles, when a peer or the server is not on 127.0.0.0/8: waits (at
/// most o.network_wait_seconds) until Fast DDS sees a running interface other than loopback
/// with an IPv4 address. Fast DDS 2.9 announces the addresses of the interfaces running when
/// the participant is created and never looks again: a process started before its link came
/// up (a robot at boot; a fresh veth, whose carrier shows a moment after `ip link set up`)
/// announces 127.0.0.1 only, is discovered through its initial peers all the same, and then
/// never receives a sample. Returns "" or why not (nothing came up in time).
std::string wait_for_network(const DdsOptions& o);

/// The files of participant `name` in a certificate folder (DdsOptions::secure).
struct SecureFiles {
  std::string identity_ca, permissions_ca, governance, cert, key, permissions;
};
SecureFiles secure_files(const std::string& dir, const std::string& name);

/// Checks the certificate set for participant `name` before Fast DDS sees it: every file
/// readable, the certificate within its validity, issued by the identity CA, matching its key,
/// the governance and permissions signed by the permissions CA. Returns "" or the reason,
/// naming the file.
std::string check_secure_files(const std::string& dir, const std::string& name);

/// Checks the options (profile name, addresses, domain range); returns "" or the reason.
std::string validate(const DdsOptions& o);

/// Creates a participant named `name` on o.domain with the chosen profile and `listener`
/// (may be null; it must outlive the participant). Throws std::runtime_error with the reason.
eprosima::fastdds::dds::DomainParticipant* create_participant(
    const DdsOptions& o, const std::string& name,
    eprosima::fastdds::dds::DomainParticipantListener* listener);

/// Claims the lowest Fast DDS participant id of `domain` whose shared-memory port has left no
/// file in `shm_dir` (no live process holds it, and none that died did) and that no live
/// process has claimed, or returns -1 if there is none. A port a dead process held is never
/// taken again while its files stay (see create_participant, profile localhost). The claim is
/// a lock on `shm_dir`/flockmap_claim_portP, held until this process ends: two processes that
/// ask at once get two ids.
int fresh_participant_id(int domain, const std::string& shm_dir);

/// Deletes the participant and everything it created.
void destroy_participant(eprosima::fastdds::dds::DomainParticipant* p);

}  // namespace flockmap::dds
