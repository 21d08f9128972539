#include "server/autonomy/manipulation/arm_sequence.h"

#include <cmath>
#include <cstdio>
#include <utility>

namespace youbot::autonomy::manipulation {
ArmStep TrajectoryStep(std::string name, const JointTrajectory& trajectory) {
  ArmStep s;
  s.kind = ArmStep::Kind::kTrajectory;
  s.name = std::move(name);
  s.trajectory = trajectory;
  return s;
}

ArmStep GripperStep(std::string name, bool close) {
  ArmStep s;
  s.kind = ArmStep::Kind::kGripper;
  s.name = std::move(name);
  s.close = close;
  return s;
}

ArmSequence::ArmSequence(std::vector<ArmStep> steps, const ArmSequenceOptions& options)
    : steps_(std::move(steps)), options_(options) {
  if (steps_.empty()) state_ = SequenceState::kDone;
}

std::string ArmSequence::step_name() const { return index_ < steps_.size() ? steps_[index_].name : std::string(); }

void ArmSequence::Next(double time) {
  ++index_;
  step_start_ = time;
  if (index_ >= steps_.size()) state_ = SequenceState::kDone;
}

void ArmSequence::Fail(const std::string& error) {
  state_ = SequenceState::kFailed;
  error_ = error;
}

SequenceState ArmSequence::Tick(const SensorFrame& sensors, CommandFrame* command) {
  // Several instantaneous steps may finish in one tick; each real step takes at least one.
  for (int guard = 0; guard < 4 && state_ == SequenceState::kRunning; ++guard) {
    const ArmStep& step = steps_[index_];
    if (step_start_ < 0) step_start_ = sensors.time;
    const double t = sensors.time - step_start_;
    switch (step.kind) {
      case ArmStep::Kind::kTrajectory: {
        if (step.trajectory.empty()) {
          Next(sensors.time);
          continue;
        }
        command->arm_targets = step.trajectory.Sample(t);
        if (t < step.trajectory.duration()) return state_;
        const JointVector& end = step.trajectory.points.back();
        double error = 0;
        for (int i = 0; i < 5; ++i) error = std::max(error, std::fabs(sensors.arm.joints[i] - end[i]));
        if (error <= options_.settle_tolerance) {
          Next(sensors.time);
          return state_;
        }
        if (t > step.trajectory.duration() + options_.settle_timeout) {
          char text[160];
          std::snprintf(text, sizeof(text), "%s: the arm stopped %.3f rad from its target", step.name.c_str(), error);
          Fail(text);
        }
        return state_;
      }
      case ArmStep::Kind::kGripper:
        command->gripper_closed = step.close;
        if (t < options_.gripper_time) return state_;
        Next(sensors.time);
        return state_;
      case ArmStep::Kind::kWait:
        if (t < step.seconds) return state_;
        Next(sensors.time);
        return state_;
      case ArmStep::Kind::kCheckHeld: {
        const double gap = sensors.arm.gripper_opening;
        if (!IsHeld(gap, step.grasp, options_.grasp)) {
          char text[160];
          std::snprintf(text, sizeof(text), "%s: not held (finger gap %.1f mm, expected %.1f mm)", step.name.c_str(),
                        gap * 1e3, step.grasp.width * 1e3);
          Fail(text);
          return state_;
        }
        Next(sensors.time);
        continue;
      }
    }
  }
  return state_;
}

std::vector<ArmStep> PickSteps(const GraspPlan& grasp, const JointTrajectory& to_pre) {
  std::vector<ArmStep> steps;
  steps.push_back(GripperStep("open", false));
  steps.push_back(TrajectoryStep("to pre-grasp", to_pre));
  steps.push_back(TrajectoryStep("approach", grasp.approach));
  steps.push_back(GripperStep("close", true));
  ArmStep check;
  check.kind = ArmStep::Kind::kCheckHeld;
  check.name = "check hold";
  check.grasp = grasp;
  steps.push_back(check);
  steps.push_back(TrajectoryStep("lift", grasp.lifting));
  return steps;
}

std::vector<ArmStep> PlaceSteps(const PlacePlan& place, const JointTrajectory& to_above, const JointTrajectory& away) {
  std::vector<ArmStep> steps;
  steps.push_back(TrajectoryStep("over the spot", to_above));
  steps.push_back(TrajectoryStep("lower", place.lowering));
  steps.push_back(GripperStep("release", false));
  steps.push_back(TrajectoryStep("retreat", place.retreating));
  steps.push_back(TrajectoryStep("away", away));
  return steps;
}

}  // namespace youbot::autonomy::manipulation
