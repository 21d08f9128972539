// Arm motions: Cartesian lines, joint-space moves around a table, the collision model.
#include "server/autonomy/manipulation/arm_motion.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace youbot::autonomy::manipulation {
namespace {

constexpr double kPi = std::numbers::pi;

JointVector MustSolve(const ArmKinematics& k, const GripperPose& pose) {
  const IkResult r = k.Solve(pose);
  EXPECT_EQ(r.status, IkStatus::kOk) << pose.position.transpose() << " pitch " << pose.pitch;
  return r.best.q;
}

double DistanceToSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
  return (a + t * (b - a) - p).norm();
}

// The largest joint speed along a trajectory relative to the joint's mean-speed limit.
double PeakSpeedRatio(const JointTrajectory& t, const MotionOptions& o) {
  double worst = 0;
  for (size_t k = 1; k < t.points.size(); ++k) {
    const double dt = t.times[k] - t.times[k - 1];
    for (int i = 0; i < 5; ++i) worst = std::max(worst, std::fabs(t.points[k][i] - t.points[k - 1][i]) / dt / o.joint_speed[i]);
  }
  return worst;
}

TEST(ArmMotion, CartesianApproachFollowsAStraightLine) {
  const ArmKinematics k;
  const ArmMotionPlanner planner(k);
  const double pitch = 140 * kPi / 180;
  const GripperPose above{{0.395, 0.02, 0.307}, pitch, 0.3};
  const GripperPose grasp{{0.395, 0.02, 0.227}, pitch, 0.3};
  const JointVector start = MustSolve(k, above);
  ArmWorld world;
  world.robot = RobotBody();
  world.tables.push_back({{0.395 + 0.30, 0.0}, 0.4, 0.185});
  const MotionResult m = planner.CartesianMove(start, grasp, world);
  ASSERT_TRUE(m.ok) << m.error;
  const JointTrajectory& t = m.trajectory;
  ASSERT_GE(t.points.size(), 3u);
  EXPECT_GE(t.duration(), 0.08 / planner.options().linear_speed - 1e-9);
  for (int n = 0; n <= 200; ++n) {
    const GripperPose p = k.Forward(t.Sample(t.duration() * n / 200));
    EXPECT_LT(DistanceToSegment(p.position, above.position, grasp.position), 1e-3);
    EXPECT_NEAR(p.pitch, pitch, 1e-3);
  }
  const GripperPose end = k.Forward(t.points.back());
  EXPECT_LT((end.position - grasp.position).norm(), 1e-6);
  EXPECT_NEAR(end.roll, 0.3, 1e-6);
  // Smoothstep timing: the peak is 1.5x the mean speed limit.
  EXPECT_LE(PeakSpeedRatio(t, planner.options()), 1.5 + 0.05);
}

TEST(ArmMotion, CartesianMoveToAnUnreachablePointFails) {
  const ArmKinematics k;
  const ArmMotionPlanner planner(k);
  const JointVector start = MustSolve(k, {{0.40, 0.0, 0.30}, 2.4, 0.0});
  const MotionResult m = planner.CartesianMove(start, {{1.10, 0.0, 0.30}, 2.4, 0.0}, ArmWorld{});
  EXPECT_FALSE(m.ok);
  EXPECT_NE(m.error.find("out of reach"), std::string::npos) << m.error;
  EXPECT_TRUE(m.trajectory.empty());
}

TEST(ArmMotion, CollisionModelSeesTheBaseTheTableAndTheFloor) {
  const ArmKinematics k;
  const ArmMotionPlanner planner(k);
  ArmWorld world;
  world.robot = RobotBody();
  world.tables.push_back({{0.80, 0.0}, 0.4, 0.185});
  EXPECT_FALSE(planner.Collision({0, 0, 0, 0, 0}, world).has_value());
  // Gripper pointing down onto the front of the deck.
  const auto base = planner.Collision(MustSolve(k, {{0.26, 0.0, 0.16}, kPi, 0.0}), world);
  ASSERT_TRUE(base.has_value());
  EXPECT_EQ(base->rfind("robot", 0), 0u) << *base;
  // Into the table top, and the floor beside the base.
  EXPECT_EQ(planner.Collision(MustSolve(k, {{0.45, 0.0, 0.18}, 2.4, 0.0}), world).value_or(""), "table");
  EXPECT_EQ(planner.Collision(MustSolve(k, {{0.167, 0.35, 0.03}, 2.4, 0.0}), world).value_or(""), "floor");
  // The same table-top pose 4 cm higher is free (a grasp height).
  EXPECT_FALSE(planner.Collision(MustSolve(k, {{0.45, 0.0, 0.227}, 2.4, 0.0}), world).has_value());
  // A held object hanging below the gripper reaches the table first.
  const JointVector high = MustSolve(k, {{0.42, 0.0, 0.30}, 2.4, 0.0});
  EXPECT_FALSE(planner.Collision(high, world).has_value());
  HeldObject held;
  held.center = {0.0, 0.0, 0.08};
  held.half = {0.025, 0.025, 0.08};
  EXPECT_EQ(planner.Collision(high, world, held).value_or(""), "table");
}

TEST(ArmMotion, JointMoveGoesOverTheTableWhenTheDirectSweepHitsIt) {
  const ArmKinematics k;
  const ArmMotionPlanner planner(k);
  ArmWorld world;
  world.robot = RobotBody();
  world.tables.push_back({{0.80, 0.0}, 0.4, 0.185});
  // Low beside the base on the left, to the same on the right: swinging j1 straight across
  // sweeps the gripper through the table in front.
  const JointVector left = MustSolve(k, {{0.167, 0.33, 0.10}, 2.4, 0.0});
  const JointVector right = MustSolve(k, {{0.167, -0.33, 0.10}, 2.4, 0.0});
  ASSERT_FALSE(planner.Collision(left, world).has_value());
  ASSERT_FALSE(planner.Collision(right, world).has_value());
  bool direct_hits = false;
  for (int n = 0; n <= 20; ++n) {
    JointVector q;
    for (int i = 0; i < 5; ++i) q[i] = left[i] + (right[i] - left[i]) * n / 20.0;
    direct_hits = direct_hits || planner.Collision(q, world).value_or("") == "table";
  }
  ASSERT_TRUE(direct_hits);
  const MotionResult m = planner.JointMove(left, right, world);
  ASSERT_TRUE(m.ok) << m.error;
  const JointTrajectory& t = m.trajectory;
  for (int n = 0; n <= 400; ++n) {
    const JointVector q = t.Sample(t.duration() * n / 400);
    EXPECT_TRUE(k.WithinLimits(q));
    const auto hit = planner.Collision(q, world);
    EXPECT_FALSE(hit.has_value()) << "at " << n << ": " << hit.value_or("");
  }
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(t.points.back()[i], right[i], 1e-12);
  EXPECT_LE(PeakSpeedRatio(t, planner.options()), 1.5 + 0.05);
  // Without a table the direct sweep is taken: a shorter move.
  ArmWorld open;
  open.robot = RobotBody();
  const MotionResult d = planner.JointMove(left, right, open);
  ASSERT_TRUE(d.ok) << d.error;
  EXPECT_LT(d.trajectory.duration(), t.duration());
}

TEST(ArmMotion, JointMoveRefusesTargetsBeyondTheLimits) {
  const ArmKinematics k;
  const ArmMotionPlanner planner(k);
  const MotionResult m = planner.JointMove({0, 0, 0, 0, 0}, {0, 2.0, 0, 0, 0}, ArmWorld{});
  EXPECT_FALSE(m.ok);
  EXPECT_NE(m.error.find("limits"), std::string::npos);
}

TEST(ArmMotion, TrajectorySamplesAndAppends) {
  JointTrajectory a;
  a.times = {0.0, 1.0};
  a.points = {JointVector{0, 0, 0, 0, 0}, JointVector{1, 2, 3, 4, 5}};
  EXPECT_NEAR(a.Sample(0.5)[1], 1.0, 1e-12);
  EXPECT_NEAR(a.Sample(-1)[4], 0.0, 1e-12);
  EXPECT_NEAR(a.Sample(9)[4], 5.0, 1e-12);
  JointTrajectory b;
  b.times = {0.0, 2.0};
  b.points = {JointVector{1, 2, 3, 4, 5}, JointVector{1, 2, 3, 4, 7}};
  a.Append(b);
  EXPECT_NEAR(a.duration(), 3.0, 1e-12);
  EXPECT_NEAR(a.Sample(2.0)[4], 6.0, 1e-12);
}

}  // namespace
}  // namespace youbot::autonomy::manipulation
