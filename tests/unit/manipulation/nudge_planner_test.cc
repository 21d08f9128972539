// Nudge planning on synthetic tables and objects: a plan exists for near-centre objects and
// makes them graspable, stays within the joint limits and clear of the robot, the table and
// the other objects, never pushes an object through another or off the table.
#include "server/autonomy/manipulation/nudge_planner.h"

#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "server/autonomy/perception/options_json.h"

namespace youbot::autonomy::manipulation {
namespace {

constexpr double kPi = std::numbers::pi;
using perception::ObjectEstimate;
using perception::ObjectPosture;
using perception::ObjectShape;

const TableEstimate kTable{{-1.0, 2.0}, 0.4, 0.185};
const JointVector kHome{0, 0, 0, 0, 0};

Eigen::Vector2d Polar(double bearing, double radius) {
  return kTable.center + radius * Eigen::Vector2d(std::cos(bearing), std::sin(bearing));
}

ObjectEstimate Standing(const Eigen::Vector2d& xy, double height, ObjectShape shape, double yaw) {
  ObjectEstimate o;
  o.center = {xy.x(), xy.y(), kTable.height + height / 2};
  o.centroid = o.center;
  o.height = o.length = height;
  o.shape = shape;
  o.yaw = std::remainder(yaw, kPi / 2);
  o.posture = ObjectPosture::kStanding;
  return o;
}

// The arm's world at the plan's base pose, the other objects as boxes (not inflated).
ArmWorld WorldOf(const NudgePlan& plan, const std::vector<ObjectEstimate>& others) {
  ArmWorld w;
  w.robot = RobotBody();
  w.tables.push_back({MapToBase(plan.base_pose, {kTable.center.x(), kTable.center.y(), 0}).head<2>(), kTable.radius,
                      kTable.height});
  for (const ObjectEstimate& o : others) {
    w.boxes.push_back({"object", MapToBase(plan.base_pose, o.center), {0.025, 0.025, o.height / 2},
                       o.yaw - plan.base_pose.z()});
  }
  return w;
}

// Every joint vector of every trajectory of the plan.
std::vector<JointVector> AllPoints(const NudgePlan& plan) {
  std::vector<JointVector> out;
  for (const JointTrajectory* t : {&plan.lowering, &plan.sweeping, &plan.backing, &plan.lifting}) {
    out.insert(out.end(), t->points.begin(), t->points.end());
  }
  return out;
}

TEST(NudgeDock, FacesTheTableCentreWithItsFrontDockGapFromTheRim) {
  const NudgeOptions o;
  for (double bearing : {-2.0, 0.0, 1.0, 3.1}) {
    const Eigen::Vector3d base = NudgeDockPose(kTable, bearing);
    const Eigen::Vector3d c = MapToBase(base, {kTable.center.x(), kTable.center.y(), 0});
    EXPECT_NEAR(c.y(), 0.0, 1e-12);  // straight ahead
    EXPECT_NEAR(c.x() - o.base_front - kTable.radius, o.dock_gap, 1e-12);
  }
}

TEST(NudgePlanner, MovesANearCentreObjectIntoGraspableRange) {
  const ArmKinematics k;
  const ArmMotionPlanner planner(k);
  for (double bearing : {0.3, 1.9, -2.4}) {
    for (ObjectShape shape : {ObjectShape::kBox, ObjectShape::kCylinder}) {
      const ObjectEstimate o = Standing(Polar(bearing, 0.05), 0.09, shape, 0.4);
      const Eigen::Vector3d side = DockPose(kTable, DockBearing(kTable, o));
      ASSERT_FALSE(PlanGrasp(o, side, kTable, planner, kHome).ok) << "premise: out of reach";
      const NudgePlan plan = ChooseNudge(o, {}, kTable, planner, kHome);
      ASSERT_TRUE(plan.ok) << plan.reason;
      EXPECT_GE(plan.expected_distance, NudgeOptions{}.min_final_distance - 1e-9);
      EXPECT_NEAR(plan.expected_distance, (plan.expected.center.head<2>() - kTable.center).norm(), 1e-12);
      // Graspable where it is predicted to end up.
      const Eigen::Vector3d dock = DockPose(kTable, DockBearing(kTable, plan.expected));
      EXPECT_TRUE(PlanGrasp(plan.expected, dock, kTable, planner, kHome).ok);
      // The pads' lowest point tip_clearance above the table, the object between them.
      const Eigen::Vector3d start = k.Forward(plan.q_start).position;
      EXPECT_NEAR(start.z(), plan.push_height, 1e-6);
      const Eigen::Vector3d obj = MapToBase(plan.base_pose, o.center);
      EXPECT_NEAR(k.Azimuth(start), k.Azimuth(obj), 1e-6);
      // Only j1 moves while pushing and backing off.
      for (const JointTrajectory* t : {&plan.sweeping, &plan.backing}) {
        for (const JointVector& q : t->points) {
          for (int i = 1; i < 5; ++i) EXPECT_NEAR(q[i], t->points.front()[i], 1e-12);
        }
      }
      EXPECT_NEAR(plan.sweeping.points.back()[0] - plan.sweeping.points.front()[0], plan.sweep, 1e-12);
      // The trajectories join up.
      for (int i = 0; i < 5; ++i) {
        EXPECT_NEAR(plan.lowering.points.back()[i], plan.sweeping.points.front()[i], 1e-9);
        EXPECT_NEAR(plan.sweeping.points.back()[i], plan.backing.points.front()[i], 1e-9);
        EXPECT_NEAR(plan.backing.points.back()[i], plan.lifting.points.front()[i], 1e-9);
      }
      EXPECT_NEAR(k.Forward(plan.q_lifted).position.z() - plan.push_height, NudgeOptions{}.lift_height, 1e-6);
    }
  }
}

TEST(NudgePlanner, StaysWithinJointLimitsAndClearOfTheRobotTheTableAndTheOthers) {
  const ArmKinematics k;
  const ArmMotionPlanner planner(k);
  const ObjectEstimate o = Standing(Polar(1.0, 0.06), 0.1, ObjectShape::kBox, 0.2);
  const std::vector<ObjectEstimate> others = {Standing(Polar(2.2, 0.2), 0.08, ObjectShape::kCylinder, 0.0),
                                              Standing(Polar(-0.6, 0.22), 0.12, ObjectShape::kBox, -0.5),
                                              Standing(Polar(-2.5, 0.25), 0.06, ObjectShape::kBox, 0.7)};
  const NudgePlan plan = ChooseNudge(o, others, kTable, planner, kHome);
  ASSERT_TRUE(plan.ok) << plan.reason;
  const ArmWorld world = WorldOf(plan, others);
  for (const JointVector& q : AllPoints(plan)) {
    EXPECT_TRUE(k.WithinLimits(q));
    const auto hit = planner.Collision(q, world);
    EXPECT_FALSE(hit.has_value()) << *hit;
  }
  // The pushed object's predicted end keeps its distance from the others.
  for (const ObjectEstimate& other : others) {
    EXPECT_GE(perception::FootprintGap(plan.expected, other), NudgeOptions{}.min_clearance - 1e-9);
  }
}

TEST(NudgePlanner, NeverPushesThroughAnotherObject) {
  const ArmKinematics k;
  const ArmMotionPlanner planner(k);
  const ObjectEstimate o = Standing(Polar(kPi / 2, 0.05), 0.09, ObjectShape::kCylinder, 0.0);
  // From its own bearing the sweep would go east or west; block east.
  const ObjectEstimate east = Standing(Polar(0.2, 0.17), 0.08, ObjectShape::kBox, 0.0);
  const NudgePlan plan = ChooseNudge(o, std::vector<ObjectEstimate>{east}, kTable, planner, kHome);
  ASSERT_TRUE(plan.ok) << plan.reason;
  // Its whole predicted path (about j1 from the start to the end) stays clear of the blocker.
  const Eigen::Vector2d j1 = BaseToMap(plan.base_pose, {k.geometry().j1[0], 0, 0}).head<2>();
  const Eigen::Vector2d a = o.center.head<2>() - j1, b = plan.expected.center.head<2>() - j1;
  const double turn = std::remainder(std::atan2(b.y(), b.x()) - std::atan2(a.y(), a.x()), 2 * kPi);
  for (int i = 0; i <= 20; ++i) {
    const double t = std::atan2(a.y(), a.x()) + turn * i / 20;
    ObjectEstimate p = o;
    p.center.head<2>() = j1 + a.norm() * Eigen::Vector2d(std::cos(t), std::sin(t));
    EXPECT_GE(perception::FootprintGap(p, east), NudgeOptions{}.min_clearance - 1e-9) << i;
  }
  // Surrounded on every side: no nudge, with the reason.
  std::vector<ObjectEstimate> ring;
  for (int i = 0; i < 8; ++i) ring.push_back(Standing(Polar(i * kPi / 4, 0.15), 0.08, ObjectShape::kCylinder, 0.0));
  const NudgePlan none = ChooseNudge(Standing(kTable.center, 0.09, ObjectShape::kCylinder, 0.0), ring, kTable,
                                     planner, kHome);
  EXPECT_FALSE(none.ok);
  EXPECT_FALSE(none.reason.empty());
}

TEST(NudgePlanner, NeverPushesOffTheTable) {
  const ArmKinematics k;
  const ArmMotionPlanner planner(k);
  const ObjectEstimate o = Standing(Polar(-1.0, 0.04), 0.07, ObjectShape::kBox, 0.1);
  const NudgePlan plan = ChooseNudge(o, {}, kTable, planner, kHome);
  ASSERT_TRUE(plan.ok) << plan.reason;
  EXPECT_LE(plan.expected_distance + 0.025 * std::sqrt(2.0), kTable.radius - NudgeOptions{}.rim_margin + 1e-9);
  // Asking for an end beyond the rim margin is refused.
  NudgeOptions far;
  far.min_final_distance = 0.33;
  far.check_graspable = false;
  const NudgePlan refused = ChooseNudge(o, {}, kTable, planner, kHome, far);
  EXPECT_FALSE(refused.ok);
  EXPECT_NE(refused.reason.find("rim"), std::string::npos) << refused.reason;
}

TEST(NudgePlanner, OnlyStandingObjects) {
  const ArmKinematics k;
  const ArmMotionPlanner planner(k);
  ObjectEstimate o = Standing(Polar(0.0, 0.05), 0.05, ObjectShape::kBox, 0.0);
  o.posture = ObjectPosture::kLying;
  const NudgePlan plan = ChooseNudge(o, {}, kTable, planner, kHome);
  EXPECT_FALSE(plan.ok);
  EXPECT_NE(plan.reason.find("standing"), std::string::npos);
}

TEST(NudgePlanner, StepsOpenMoveLowerSweepBackOffAndLift) {
  const ArmKinematics k;
  const ArmMotionPlanner planner(k);
  const NudgePlan plan = ChooseNudge(Standing(Polar(0.5, 0.05), 0.09, ObjectShape::kBox, 0.0), {}, kTable, planner,
                                     kHome);
  ASSERT_TRUE(plan.ok) << plan.reason;
  const MotionResult to_above = planner.JointMove(kHome, plan.q_above, WorldOf(plan, {}));
  ASSERT_TRUE(to_above.ok) << to_above.error;
  const std::vector<ArmStep> steps = NudgeSteps(plan, to_above.trajectory);
  ASSERT_EQ(steps.size(), 6u);
  EXPECT_EQ(steps[0].kind, ArmStep::Kind::kGripper);
  EXPECT_FALSE(steps[0].close);
  for (size_t i = 1; i < steps.size(); ++i) EXPECT_EQ(steps[i].kind, ArmStep::Kind::kTrajectory);
  EXPECT_EQ(steps[3].trajectory.points.size(), plan.sweeping.points.size());
  // The push is slow: j1 at most 1.5x the mean sweep speed between samples.
  const JointTrajectory& s = plan.sweeping;
  for (size_t i = 1; i < s.points.size(); ++i) {
    const double v = std::fabs(s.points[i][0] - s.points[i - 1][0]) / (s.times[i] - s.times[i - 1]);
    EXPECT_LE(v, 1.5 * NudgeOptions{}.sweep_speed + 1e-6);
  }
}

TEST(NudgeOptionsJson, ReadsFieldsKeepsDefaultsAndRejectsUnknownKeys) {
  NudgeOptions o;
  std::string error;
  ASSERT_TRUE(LoadOptions(nlohmann::json::parse(R"({"dock_gap": 0.04, "check_graspable": false})"), &o, &error))
      << error;
  EXPECT_DOUBLE_EQ(o.dock_gap, 0.04);
  EXPECT_FALSE(o.check_graspable);
  EXPECT_DOUBLE_EQ(o.sweep_speed, NudgeOptions{}.sweep_speed);
  EXPECT_FALSE(LoadOptions(nlohmann::json::parse(R"({"dock_gapp": 0.04})"), &o, &error));
  EXPECT_NE(error.find("dock_gapp"), std::string::npos);
}

}  // namespace
}  // namespace youbot::autonomy::manipulation
