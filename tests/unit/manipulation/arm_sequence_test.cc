// ArmSequence against a fake arm: joints follow their targets with a lag, the fingers stop
// on an object of the planned width or close fully on nothing.
#include "server/autonomy/manipulation/arm_sequence.h"

#include <cmath>

#include <gtest/gtest.h>

namespace youbot::autonomy::manipulation {
namespace {

const TableEstimate kTable{{0.0, 0.0}, 0.4, 0.185};

struct FakeArm {
  SensorFrame frame;
  bool closed = false;
  bool object_between = true;
  double lag = 0.3;  // fraction of the remaining error closed per tick
  std::vector<std::string> log;

  void Apply(const CommandFrame& c) {
    if (c.gripper_closed) closed = *c.gripper_closed;
    if (c.arm_targets) {
      for (int i = 0; i < 5; ++i) frame.arm.joints[i] += lag * ((*c.arm_targets)[i] - frame.arm.joints[i]);
    }
    frame.arm.gripper_opening = !closed ? 0.082 : object_between ? 0.0495 : 0.002;
    frame.time += 0.05;
  }
};

struct Planned {
  GraspPlan grasp;
  MotionResult to_pre;
};

Planned PlanCylinder() {
  const ArmKinematics k;
  const ArmMotionPlanner planner(k);
  perception::ObjectEstimate cylinder;
  const double bearing = 1.0;
  cylinder.center = {0.3 * std::cos(bearing), 0.3 * std::sin(bearing), kTable.height + 0.025};
  cylinder.height = cylinder.length = 0.05;
  cylinder.shape = perception::ObjectShape::kCylinder;
  const Eigen::Vector3d base = DockPose(kTable, bearing);
  Planned p;
  p.grasp = PlanGrasp(cylinder, base, kTable, planner, {0, 0, 0, 0, 0});
  EXPECT_TRUE(p.grasp.ok) << p.grasp.reason;
  ArmWorld world;
  world.robot = RobotBody();
  p.to_pre = planner.JointMove({0, 0, 0, 0, 0}, p.grasp.q_pre, world);
  EXPECT_TRUE(p.to_pre.ok) << p.to_pre.error;
  return p;
}

TEST(ArmSequence, PickRunsToTheLiftPoseWhenTheObjectIsHeld) {
  const Planned p = PlanCylinder();
  ArmSequence seq(PickSteps(p.grasp, p.to_pre.trajectory));
  FakeArm arm;
  bool closed_before_check = false;
  int ticks = 0;
  for (; ticks < 2000 && seq.state() == SequenceState::kRunning; ++ticks) {
    CommandFrame c;
    if (seq.step_name() == "check hold") closed_before_check = arm.closed;
    seq.Tick(arm.frame, &c);
    arm.Apply(c);
  }
  ASSERT_EQ(seq.state(), SequenceState::kDone) << seq.error() << " at " << seq.step_name();
  EXPECT_TRUE(arm.closed);
  EXPECT_TRUE(closed_before_check);
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(arm.frame.arm.joints[i], p.grasp.q_lift[i], 0.03);
  // At least the planned durations plus the two gripper waits.
  const double planned = p.to_pre.trajectory.duration() + p.grasp.approach.duration() + p.grasp.lifting.duration() + 2.0;
  EXPECT_GE(arm.frame.time, planned);
}

TEST(ArmSequence, ClosingOnNothingFailsTheHoldCheckAndStopsBeforeTheLift) {
  const Planned p = PlanCylinder();
  ArmSequence seq(PickSteps(p.grasp, p.to_pre.trajectory));
  FakeArm arm;
  arm.object_between = false;
  for (int ticks = 0; ticks < 2000 && seq.state() == SequenceState::kRunning; ++ticks) {
    CommandFrame c;
    seq.Tick(arm.frame, &c);
    arm.Apply(c);
  }
  ASSERT_EQ(seq.state(), SequenceState::kFailed);
  EXPECT_NE(seq.error().find("not held"), std::string::npos) << seq.error();
  EXPECT_NE(seq.error().find("2.0 mm"), std::string::npos) << seq.error();
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(arm.frame.arm.joints[i], p.grasp.q_grasp[i], 0.03);
}

TEST(ArmSequence, AnArmThatCannotReachItsTargetTimesOut) {
  JointTrajectory t;
  t.times = {0.0, 0.5};
  t.points = {JointVector{0, 0, 0, 0, 0}, JointVector{0.5, 0, 0, 0, 0}};
  ArmStep step;
  step.kind = ArmStep::Kind::kTrajectory;
  step.name = "reach";
  step.trajectory = t;
  ArmSequence seq({step});
  FakeArm arm;
  arm.lag = 0.0;  // a stuck arm
  int ticks = 0;
  for (; ticks < 500 && seq.state() == SequenceState::kRunning; ++ticks) {
    CommandFrame c;
    seq.Tick(arm.frame, &c);
    arm.Apply(c);
  }
  ASSERT_EQ(seq.state(), SequenceState::kFailed);
  EXPECT_NE(seq.error().find("reach: the arm stopped 0.500 rad"), std::string::npos) << seq.error();
  EXPECT_LE(arm.frame.time, 0.5 + ArmSequenceOptions{}.settle_timeout + 0.2);
}

}  // namespace
}  // namespace youbot::autonomy::manipulation
