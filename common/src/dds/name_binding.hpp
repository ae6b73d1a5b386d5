#pragma once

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
/// runs out). Names prove nothing against a hostile peer: identity by certificate is for
/// --secure.
class NameBinding {
 public:
  using Prefix = eprosima::fastrtps::rtps::GuidPrefix_t;

  /// Participant `p` named `name` was discovered; returns whether it speaks for the name now.
  bool discovered(const std::string& name, const Prefix& p, core::AgentId agent);
  /// What `left` did: the bound participant went, and a waiting one speaks for the name now.
  struct Left {
    bool bound = false;
    bool taken_over = false;
  };
  /// Participant `p` named `name` went.
  Left left(const std::string& name, const Prefix& p, core::AgentId agent);
  /// Whom a sample of participant `p` is from (name "" and agent -1: no one bound).
  const Sender& sender_of(const Prefix& p) const;

 private:
  std::map<Prefix, Sender> sender_of_prefix_;
  std::map<std::string, Prefix> prefix_of_name_;
  std::map<std::string, Prefix> claimant_of_name_;  ///< waits for the name
};

}  // namespace flockmap::dds::detail
