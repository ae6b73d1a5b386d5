#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "flockmap/agent/agent_node.hpp"
#include "flockmap/protocol/bus.hpp"
#include "flockmap/protocol/membership.hpp"
#include "flockmap/protocol/schedule.hpp"

namespace flockmap::agent {

/// Drives an AgentNode through the lock-step protocol over a Bus. poll() never blocks: it
/// does everything the received samples allow and returns; the owner calls it again when
/// something new has arrived (the in-memory swarm: round-robin; a process: after a wait).
///
/// Per step t: publish pose(t) (with this agent's view of step t and the membership changes
/// it knows of); wait for pose(t) of every agreed member it does not suspect and that can be
/// within communication range at t (local waiting: a member whose latest pose, of step s,
/// lies farther than r + |t - s| max_speed dt cannot, see skip_distant()); at a selection
/// step, take the leader's command if one came and announce it, then wait until min(k,
/// members) announcements are in; at a sensing step, measure and run `rounds` consensus
/// rounds, waiting each round for the iterates of the neighbours that list this agent too;
/// publish the fused map when due; if informed, wait for the leader's command of step t;
/// control and integrate. The informed role changes hands only by a protocol::Handover
/// (learned from the leader's commands and from poses, repeated in this agent's poses until it
/// takes effect): from its step the agent giving the role stops following the leader, and the
/// one taking it waits for the leader's command.
///
/// Membership is the protocol's (protocol::Membership): a member this agent suspects is not
/// waited for and is proposed to leave; agents asking to join are proposed to join. An agent
/// that finds itself out of the agreed view (the others dropped it while it did not answer),
/// or that starts as a joiner, asks to join and resumes at the step the swarm admits it. When
/// two sides each dropped the other (a partition that healed), the smaller one does so
/// (Membership::prevails).
class AgentRunner {
 public:
  enum class Phase { pose, poses, roles, iterates, command, joining, finished };

  /// @pre node and bus outlive the runner. `join`: this agent starts into a running swarm
  /// (it is not one of the members of step 0).
  AgentRunner(AgentNode& node, protocol::Bus& bus, const protocol::Schedule& schedule,
              bool join = false);

  /// Advances as far as possible; true if anything happened.
  bool poll();

  bool finished() const { return phase_ == Phase::finished; }
  core::Step step() const { return step_; }
  Phase phase() const { return phase_; }
  int round() const { return round_; }
  /// Whether this agent is (for now) outside the swarm, asking to join.
  bool joining() const { return phase_ == Phase::joining; }
  /// The members of the current step.
  const std::vector<core::AgentId>& members() const { return roster_.members; }
  /// The agents whose samples the last poll() was waiting for (empty: waiting for the leader,
  /// or not waiting).
  const std::vector<core::AgentId>& waiting_for() const { return waiting_for_; }
  const protocol::Membership& membership() const { return membership_; }
  /// How often this agent was admitted into a running swarm, and the steps it was out of it.
  int joins() const { return joins_; }
  core::Step steps_out() const { return steps_out_; }
  /// How often this agent gave way to a rival view: it was on the smaller side of a
  /// partition that healed (Membership::prevails), left and asked to join the other side.
  int rival_yields() const { return rival_yields_; }
  /// The handovers of the informed role this agent knows of (late(): learned too late).
  const protocol::Handovers& handovers() const { return handovers_; }

  /// An agent that suspects every other member at once does not go on alone: that is most
  /// likely its own doing (it was paused or cut off, and on waking every lease it holds had
  /// run out), and alone it would run ahead of a swarm that has dropped it. It waits for the
  /// others (waiting_for()) until one answers, or until the process gives up on them after its
  /// timeout (this call): then it goes on without them.
  void give_up(const std::vector<core::AgentId>& agents);
  /// Steps at which this agent waited because it suspected every other member.
  core::Step steps_alone() const { return steps_alone_; }
  /// Local waiting: of the other members' poses of every step this agent went through
  /// (others()), how many it went on without, because they had not come and the speed bound
  /// showed that their senders could not be its neighbours then (distant()). Poses that had
  /// come are read anyway; so this depends on timing, the neighbour sets do not.
  std::uint64_t distant() const { return distant_; }
  std::uint64_t others() const { return others_; }

  /// A member this agent suspected and went on without (a step, or the rest of a step's
  /// rounds), whose leave it then took back because the member answered again before the
  /// leave went out: the swarm keeps it, but this agent's step `step` was computed without
  /// it, so if the two were neighbours then, the run is no longer the lock-step one (nor
  /// bit-identical to `flockmap sim`).
  /// No one else can know of it; the run's results must say so (flockmap run sums these).
  struct WentWithout {
    core::AgentId agent = 0;
    core::Step step = 0;
  };
  const std::vector<WentWithout>& went_without() const { return went_without_; }

  /// Called at every step with the agent's id, the step and the poses it read at its barrier
  /// (its own among them), for audits of who was waited for (sim::NeighbourAudit).
  using PoseObserver =
      std::function<void(core::AgentId, core::Step, const std::vector<protocol::Pose>&)>;
  void set_pose_observer(PoseObserver f) { observer_ = std::move(f); }
  /// The distance per step that the bound of local waiting assumes (default max_speed dt).
  /// For tests: less than the agents really move takes away what the bound rests on.
  void set_wait_step_reach(double d) { wait_step_reach_ = d; }

 private:
  bool advance();
  bool advance_join();
  void start_sensing_or_control();
  void publish_iterate(core::Step t, int round);  ///< our iterate, naming left_out_
  void enter_command_phase();
  void publish_pose();
  bool dropped_by_others();
  bool rival_prevails(const protocol::Pose& p);
  void leave_swarm();
  void take_join_requests();
  void take_handovers(core::Step t);
  std::size_t skip_distant(core::Step t);
  bool suspects_every_other();

  AgentNode& node_;
  protocol::Bus& bus_;
  protocol::Schedule schedule_;
  protocol::Membership membership_;
  protocol::Handovers handovers_;
  bool taking_role_ = false;  ///< a handover gives us the role at this step: wait for the command
  Phase phase_ = Phase::pose;
  core::Step step_ = 0;
  int round_ = 0;
  bool announced_ = false;
  protocol::Roster roster_;
  std::vector<core::AgentId> excluded_;  ///< sorted: neighbours left out of this step's rounds
  /// Sorted: the members this step's iterates say we leave out (Iterate::without): those we
  /// went on without at the pose barrier, suspecting them, and neighbours left out since.
  std::vector<core::AgentId> left_out_;
  std::vector<core::AgentId> waiting_for_;
  core::Step join_at_ = -1;  ///< the step this agent asked to join at (joining)
  core::Step left_step_ = 0;
  int joins_ = 0;
  core::Step steps_out_ = 0;
  int rival_yields_ = 0;
  bool go_alone_ = false;         ///< gave up waiting for the others (give_up)
  core::Step alone_step_ = -1;    ///< the last step at which it waited, alone
  core::Step steps_alone_ = 0;
  std::size_t distant_now_ = 0;  ///< members skip_distant() took out of this step's wait
  std::uint64_t distant_ = 0;
  std::uint64_t others_ = 0;
  std::vector<WentWithout> went_without_;
  PoseObserver observer_;
  double wait_step_reach_ = -1.0;  ///< negative: max_speed dt
};

const char* to_string(AgentRunner::Phase p);

}  // namespace flockmap::agent
