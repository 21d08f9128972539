// ArmSequence: runs a list of arm steps (trajectories, gripper commands, waits, a hold check)
// through RobotIO, one control tick at a time.
//
// A trajectory step streams its samples as arm joint targets, then waits until the measured
// joints are within settle_tolerance of the last sample (or fails after settle_timeout). A
// gripper step opens or closes and waits gripper_time. A hold check compares the measured
// gap between the pads with the expected object width (IsHeld) and fails with the gap when
// it does not match. PickSteps / PlaceSteps build the sequences for a GraspPlan / PlacePlan.
#ifndef YOUBOT_SERVER_AUTONOMY_MANIPULATION_ARM_SEQUENCE_H_
#define YOUBOT_SERVER_AUTONOMY_MANIPULATION_ARM_SEQUENCE_H_

#include <string>
#include <vector>

#include "server/autonomy/io/robot_io.h"
#include "server/autonomy/manipulation/arm_motion.h"
#include "server/autonomy/manipulation/grasp_planner.h"

namespace youbot::autonomy::manipulation {

struct ArmStep {
  enum class Kind { kTrajectory, kGripper, kWait, kCheckHeld };
  Kind kind = Kind::kWait;
  std::string name;
  JointTrajectory trajectory;  // kTrajectory
  bool close = false;          // kGripper
  double seconds = 0.0;        // kWait
  GraspPlan grasp;             // kCheckHeld: the expected width
};

struct ArmSequenceOptions {
  double settle_tolerance = 0.03;  // rad, largest joint error at the end of a trajectory
  double settle_timeout = 2.0;     // s after the trajectory's end
  double gripper_time = 1.0;       // s for the fingers to open or close
  GraspOptions grasp;              // held check tolerances
};

enum class SequenceState { kRunning, kDone, kFailed };

class ArmSequence {
 public:
  explicit ArmSequence(std::vector<ArmStep> steps, const ArmSequenceOptions& options = {});

  // Reads the arm state of this tick and sets the arm/gripper fields of `command`.
  SequenceState Tick(const SensorFrame& sensors, CommandFrame* command);

  SequenceState state() const { return state_; }
  const std::string& error() const { return error_; }
  // The running step's name ("" when finished).
  std::string step_name() const;
  size_t step_index() const { return index_; }

 private:
  void Next(double time);
  void Fail(const std::string& error);

  std::vector<ArmStep> steps_;
  ArmSequenceOptions options_;
  size_t index_ = 0;
  double step_start_ = -1.0;
  SequenceState state_ = SequenceState::kRunning;
  std::string error_;
};

// One trajectory step / one gripper step.
ArmStep TrajectoryStep(std::string name, const JointTrajectory& trajectory);
ArmStep GripperStep(std::string name, bool close);

// Open, joint move to the pre-grasp, approach, close, check the hold, lift.
std::vector<ArmStep> PickSteps(const GraspPlan& grasp, const JointTrajectory& to_pre);
// Move above the spot, lower, open, retreat, then `away` (e.g. to the stow pose).
std::vector<ArmStep> PlaceSteps(const PlacePlan& place, const JointTrajectory& to_above, const JointTrajectory& away);

}  // namespace youbot::autonomy::manipulation

#endif  // YOUBOT_SERVER_AUTONOMY_MANIPULATION_ARM_SEQUENCE_H_
