#pragma once

#include <chrono>
#include <functional>
#include <map>
#include <string>

#include <fastdds/rtps/common/GuidPrefix_t.hpp>

#include "flockmap/core/types.hpp"

namespace flockmap::dds::detail {

/// Who wrote a sample: the participant's name and, for an agent, its id (else -1).
struct Sender {
  std::string name;
  core::AgentId agent = -1;
};

/// Which participant speaks for each participant name. First come, first bound: a second
/// participant using a taken name is not heard while the first lives; it takes the name when
/// the first goes (a restarted process comes back before the lease of the one it replaces
/// runs out). Two that both live on is a squatter or a process started twice (taken_twice()).
/// Names prove nothing against a hostile peer: identity by certificate is for --secure.
class NameBinding {
 public:
  using Prefix = eprosima::fastrtps::rtps::GuidPrefix_t;
  using Clock = std::chrono::steady_clock;

  /// This process's own name, bound to it for good: another participant that uses it waits
  /// for it as any claimant does (and never gets it).
  void bind_self(const std::string& name, const Prefix& p);
  /// Participant `p` named `name` was discovered (at `now`); returns whether it speaks for the
  /// name now.
  bool discovered(const std::string& name, const Prefix& p, core::AgentId agent,
                  Clock::time_point now = Clock::now());
  /// A name that two live participants have used at once for longer than `grace`, as
  /// "NAME (participants P and Q)", or "" if there is none. A participant that died keeps its
  /// name only until its lease runs out, so a process restarted in its place (a leader or a
  /// monitor that flockmap run restarts) is no squatter: give at least a lease.
  /// Only names for which `binds(name)` holds are looked at (the roles' names, not tools').
  std::string taken_twice(Clock::time_point now, Clock::duration grace,
                          const std::function<bool(const std::string&)>& binds) const;
  /// What `left` did: the bound participant went, and a waiting one speaks for the name now.
  struct Left {
    bool bound = false;
    bool taken_over = false;
    /// Taken over by a participant of the same process (the first 8 bytes of the GUID
    /// prefix: host and process): the process made its participant anew (DdsBus::reopen)
    /// and goes on, it did not leave.
    bool same_process = false;
  };
  /// Participant `p` named `name` went.
  Left left(const std::string& name, const Prefix& p, core::AgentId agent);
  /// Whom a sample of participant `p` is from (name "" and agent -1: no one bound).
  const Sender& sender_of(const Prefix& p) const;

 private:
  std::map<Prefix, Sender> sender_of_prefix_;
  std::map<std::string, Prefix> prefix_of_name_;
  std::map<std::string, Prefix> claimant_of_name_;  ///< waits for the name
  std::map<std::string, Clock::time_point> claimant_since_;
  std::string self_;  ///< this process's name (bind_self)
};

}  // namespace flockmap::dds::detail
