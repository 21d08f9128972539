// The hard-table tools on a synthetic packed cluster (the default house's hard table, its
// objects relative to the table centre): the closed-gripper push (PlanPush / ChoosePush),
// the grasp from a front-on dock (ChooseFrontGrasp) and the set-down as grasped
// (PlanPlaceAsGrasped) for lying objects, the sweep that carries a whole cluster
// (ChooseClusterSweep), and the closed pads in the arm's collision model.
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "server/autonomy/manipulation/grasp_planner.h"
#include "server/autonomy/manipulation/nudge_planner.h"
#include "server/autonomy/perception/object_estimator.h"
#include "server/autonomy/perception/options_json.h"

namespace youbot::autonomy::manipulation {
namespace {

constexpr double kPi = std::numbers::pi;
using perception::ObjectEstimate;
using perception::ObjectPosture;
using perception::ObjectShape;

const TableEstimate kTable{{-5.4, 4.6}, 0.4, 0.185};
const JointVector kHome{0, 0, 0, 0, 0};

ObjectEstimate Standing(double x, double y, double height, ObjectShape shape, double yaw) {
  ObjectEstimate o;
  o.center = {kTable.center.x() + x, kTable.center.y() + y, kTable.height + height / 2};
  o.centroid = o.center;
  o.height = o.length = height;
  o.shape = shape;
  o.yaw = std::remainder(yaw, kPi / 2);
  o.footprint = {0.05, 0.05};
  o.footprint_yaw = o.yaw;
  return o;
}

ObjectEstimate Lying(double x, double y, double length, ObjectShape shape, double axis_yaw) {
  ObjectEstimate o = Standing(x, y, 0.05, shape, 0.0);
  o.posture = ObjectPosture::kLying;
  o.length = length;
  o.yaw = std::remainder(axis_yaw, kPi);
  o.axis = {std::cos(o.yaw), std::sin(o.yaw), 0.0};
  o.footprint = {length, 0.05};
  o.footprint_yaw = o.yaw;
  o.tilt = kPi / 2;
  return o;
}

// The default house's hard table (sim/scenarios/default_house.json), red box left out.
struct Cluster {
  ObjectEstimate purple = Standing(-0.017, 0.027, 0.09, ObjectShape::kCylinder, 0.0);
  ObjectEstimate cyan = Lying(0.073, 0.012, 0.104, ObjectShape::kCylinder, 0.45);
  ObjectEstimate pink = Lying(0.159, 0.019, 0.084, ObjectShape::kBox, -1.22);
  ObjectEstimate white = Standing(0.050, 0.067, 0.095, ObjectShape::kBox, -0.77);
};

// Only j1 moves along a sweep.
void ExpectOnlyJ1Turns(const JointTrajectory& sweeping) {
  for (const JointVector& q : sweeping.points) {
    for (int i = 1; i < 5; ++i) EXPECT_NEAR(q[i], sweeping.points.front()[i], 1e-12);
  }
}

// The robot and the table seen from `base`, the gripper closed.
ArmWorld ClosedPadsWorld(const Eigen::Vector3d& base) {
  ArmWorld w;
  w.robot = RobotBody();
  w.gripper_closed = true;
  w.tables.push_back(
      {MapToBase(base, {kTable.center.x(), kTable.center.y(), 0}).head<2>(), kTable.radius, kTable.height});
  return w;
}

TEST(PushPlanner, PushesTheOuterLyingBoxOfAPackedClusterFreeWithTheClosedGripper) {
  const ArmKinematics k;
  const ArmMotionPlanner planner(k);
  const Cluster c;
  const std::vector<ObjectEstimate> others = {c.purple, c.cyan, c.white};
  ASSERT_LT(perception::FootprintGap(c.pink, c.cyan), 0.01) << "premise: touching";
  ASSERT_FALSE(ChooseFrontGrasp(c.pink, others, kTable, planner, kHome).ok) << "premise: not graspable";
  const NudgePlan plan = ChoosePush(c.pink, others, kTable, planner, kHome);
  ASSERT_TRUE(plan.ok) << plan.reason;
  EXPECT_TRUE(plan.closed_gripper);
  for (const ObjectEstimate& o : others) EXPECT_GE(perception::FootprintGap(plan.expected, o), 0.035);
  const Eigen::Vector3d side = DockPose(kTable, DockBearing(kTable, plan.expected));
  EXPECT_TRUE(PlanGrasp(plan.expected, side, kTable, planner, kHome).ok ||
              ChooseFrontGrasp(plan.expected, others, kTable, planner, kHome).ok);
  // The steps close the gripper first; only j1 moves while pushing.
  const std::vector<ArmStep> steps = NudgeSteps(plan, plan.lowering);
  ASSERT_FALSE(steps.empty());
  EXPECT_EQ(steps.front().kind, ArmStep::Kind::kGripper);
  EXPECT_TRUE(steps.front().close);
  ExpectOnlyJ1Turns(plan.sweeping);
  // Within the limits and clear of the robot, the table and the others (closed pads).
  ArmWorld w = ClosedPadsWorld(plan.base_pose);
  AddObjectBoxes(others, kTable, plan.base_pose, 0.025, 0.0, &w);
  for (const JointTrajectory* t : {&plan.lowering, &plan.sweeping, &plan.backing, &plan.lifting}) {
    for (const JointVector& q : t->points) {
      EXPECT_TRUE(k.WithinLimits(q));
      EXPECT_FALSE(planner.Collision(q, w).has_value());
    }
  }
}

TEST(PushPlanner, RefusesTiltedObjectsAndPathsIntoANeighbour) {
  const ArmKinematics k;
  const ArmMotionPlanner planner(k);
  ObjectEstimate tilted = Standing(0.1, 0.1, 0.09, ObjectShape::kBox, 0.0);
  tilted.posture = ObjectPosture::kTilted;
  EXPECT_FALSE(ChoosePush(tilted, {}, kTable, planner, kHome).ok);
  // Boxed in on every side: no push.
  const ObjectEstimate o = Standing(0.15, 0.0, 0.09, ObjectShape::kBox, 0.0);
  std::vector<ObjectEstimate> ring;
  for (int i = 0; i < 8; ++i) {
    const double a = i * kPi / 4;
    ring.push_back(Standing(0.15 + 0.056 * std::cos(a), 0.056 * std::sin(a), 0.09, ObjectShape::kCylinder, 0.0));
  }
  EXPECT_FALSE(ChoosePush(o, ring, kTable, planner, kHome).ok);
}

TEST(FrontGrasp, ReachesALyingObjectNoSideOnDockReachesAndSetsItDownLying) {
  const ArmKinematics k;
  const ArmMotionPlanner planner(k);
  const ObjectEstimate o = Lying(0.159, 0.019, 0.084, ObjectShape::kBox, -1.22);
  for (double b = -kPi; b < kPi; b += 0.1) {
    ASSERT_FALSE(PlanGrasp(o, DockPose(kTable, b), kTable, planner, kHome).ok) << "premise: side-on out of reach";
  }
  const FrontGrasp f = ChooseFrontGrasp(o, {}, kTable, planner, kHome);
  ASSERT_TRUE(f.ok) << f.reason;
  EXPECT_NEAR(f.plan.center_above_table, 0.025, 1e-9);
  // Set down as grasped, it lies flat again.
  const Eigen::Vector2d spot = kTable.center + Eigen::Vector2d(0.30, -0.10);
  const PlacePlan p = PlanPlaceAsGrasped(f.plan, spot, f.base_pose, kTable, planner, f.plan.q_lift);
  ASSERT_TRUE(p.ok) << p.reason;
  const Eigen::Isometry3d g = k.GraspFrame(p.q_place);
  const Eigen::Vector3d axis = g.linear() * f.plan.axis_in_gripper;
  EXPECT_LT(std::fabs(axis.z()), 1e-6);
  const Eigen::Vector3d centre = BaseToMap(f.base_pose, g * f.plan.held.center);
  EXPECT_NEAR((centre.head<2>() - spot).norm(), 0.0, 1e-3);
  EXPECT_NEAR(centre.z(), kTable.height + 0.025 + GraspOptions{}.place_clearance, 1e-3);
  // A neighbour where the fingers close: refused.
  const Eigen::Vector3d closing = Eigen::Vector3d::UnitZ().cross(o.axis).normalized();
  ObjectEstimate n = Standing(0.159 + 0.052 * closing.x(), 0.019 + 0.052 * closing.y(), 0.09, ObjectShape::kCylinder, 0);
  const std::vector<ObjectEstimate> others = {n};
  EXPECT_FALSE(ChooseFrontGrasp(o, others, kTable, planner, kHome).ok);
}

// After a front-on grasp the front of the base faces the table: the stow pose (forward over
// the front) lies over it, so the stow is planned clear of the table and of the objects left
// there, the held object included.
TEST(FrontGrasp, StowsClearOfTheTableTheBaseFaces) {
  const ArmKinematics k;
  const ArmMotionPlanner planner(k);
  for (const ObjectEstimate& o : {Standing(0.15, 0.02, 0.12, ObjectShape::kCylinder, 0.0),
                                  Lying(0.159, 0.019, 0.084, ObjectShape::kBox, -1.22)}) {
    const std::vector<ObjectEstimate> others = {Standing(-0.20, 0.20, 0.12, ObjectShape::kBox, 0.3)};
    const FrontGrasp f = ChooseFrontGrasp(o, others, kTable, planner, kHome);
    ASSERT_TRUE(f.ok) << f.reason;
    ArmWorld world = TableWorld(kTable, f.base_pose);
    AddObjectBoxes(others, kTable, f.base_pose, 0.025, 0.01, &world);
    const MotionResult stow = PlanStow(f.plan, planner, f.plan.q_lift, world);
    ASSERT_TRUE(stow.ok) << stow.error;
    world.robot = RobotBody();
    for (const JointVector& q : stow.trajectory.points) {
      EXPECT_FALSE(planner.Collision(q, world, f.plan.held).has_value());
    }
  }
}

// A lying box lifted from a front-on dock with its neighbours just beyond it (the arm's
// state and world from a hard-table run): no joint move from the lift pose to a stow pose
// clears them, a short move up and in first does.
TEST(FrontGrasp, StowsThroughAPoseUpAndInWhenNoJointMoveClears) {
  const ArmKinematics k;
  const ArmMotionPlanner planner(k);
  GraspPlan grasp;
  grasp.grasp.pitch = 2.10;
  grasp.grasp.roll = -0.08;
  grasp.held.center = {-0.013, 0.005, 0.033};
  grasp.held.half = {0.025, 0.025, 0.053};
  const JointVector lifted{0.413, 0.366, 1.099, 0.636, -0.081};
  ArmWorld world;
  world.boxes.push_back({"object", {0.669, 0.193, 0.245}, {0.035, 0.035, 0.060}, 0.0});
  world.boxes.push_back({"object", {0.718, 0.182, 0.231}, {0.035, 0.035, 0.046}, 0.0});
  world.boxes.push_back({"object", {0.762, 0.165, 0.210}, {0.035, 0.035, 0.025}, 0.0});
  ASSERT_FALSE(planner.Collision(lifted, world, grasp.held).has_value());
  StowOptions direct_only;
  direct_only.via_rises.clear();
  EXPECT_FALSE(PlanStow(grasp, planner, lifted, world, {}, direct_only).ok);
  const MotionResult stow = PlanStow(grasp, planner, lifted, world);
  ASSERT_TRUE(stow.ok) << stow.error;
  world.robot = RobotBody();
  for (const JointVector& q : stow.trajectory.points) {
    EXPECT_FALSE(planner.Collision(q, world, grasp.held).has_value());
  }
  const GripperPose end = k.Forward(stow.trajectory.points.back());
  EXPECT_NEAR(end.pitch, grasp.grasp.pitch, 1e-3);
  EXPECT_LT(end.position.x(), k.Forward(lifted).position.x());
}

TEST(ArmCollisionModel, ClosedPadsAreNarrowerThanOpenOnes) {
  const ArmKinematics k;
  const ArmMotionPlanner planner(k);
  const JointVector q{0.0, 1.2, 0.9, 0.6, 0.0};
  // A small box at an open pad's outer tip corner (j5 frame: 51 mm along the stroke).
  ArmWorld w;
  const Eigen::Vector3d c = k.Frames(q).j5 * Eigen::Vector3d(0.011, 0.051, 0.080);
  w.boxes.push_back({"box", c, {0.003, 0.003, 0.003}, 0.0});
  w.floor_z = -1.0;
  EXPECT_TRUE(planner.Collision(q, w).has_value());
  w.gripper_closed = true;
  EXPECT_FALSE(planner.Collision(q, w).has_value());
}

TEST(PushOptionsJson, ReadsFieldsKeepsDefaultsAndRejectsUnknownKeys) {
  PushOptions o;
  std::string error;
  ASSERT_TRUE(LoadOptions(nlohmann::json::parse(R"({"max_sweep": 0.5, "max_roll_angle": 0.3})"), &o, &error))
      << error;
  EXPECT_DOUBLE_EQ(o.max_sweep, 0.5);
  EXPECT_DOUBLE_EQ(o.max_roll_angle, 0.3);
  EXPECT_DOUBLE_EQ(o.free_clearance, PushOptions{}.free_clearance);
  EXPECT_FALSE(LoadOptions(nlohmann::json::parse(R"({"max_swep": 0.5})"), &o, &error));
  EXPECT_NE(error.find("max_swep"), std::string::npos);
}

std::vector<double> EveryTenthOfARadian() {
  std::vector<double> b;
  for (int i = 0; i < 63; ++i) b.push_back(-kPi + 0.1 * i);
  return b;
}

TEST(ClusterSweep, CarriesAPackedClusterNoSinglePushFreesOutwardsAndKeepsItOnTheTable) {
  const ArmKinematics k;
  const ArmMotionPlanner planner(k);
  const Cluster c;
  const std::vector<ObjectEstimate> all = {c.purple, c.cyan, c.pink, c.white};
  // Premise: the purple cylinder near the centre has no push and no grasp.
  const std::vector<ObjectEstimate> others = {c.cyan, c.pink, c.white};
  ASSERT_FALSE(ChoosePush(c.purple, others, kTable, planner, kHome).ok);
  ASSERT_FALSE(ChooseFrontGrasp(c.purple, others, kTable, planner, kHome).ok);
  const NudgePlan plan = ChooseClusterSweep(all, kTable, EveryTenthOfARadian(), planner, kHome);
  ASSERT_TRUE(plan.ok) << plan.reason;
  EXPECT_TRUE(plan.closed_gripper);
  ASSERT_FALSE(plan.carried.empty());
  // Every carried object ends inside the rim (its outline rim_margin in), and together they gain.
  const ClusterSweepOptions options;
  for (const ObjectEstimate& o : plan.carried) {
    EXPECT_LE((o.center.head<2>() - kTable.center).norm() + 0.025 * std::sqrt(2.0),
              kTable.radius - options.rim_margin + 0.03);
  }
  EXPECT_GT(plan.expected_distance, 0.15);
  // Only j1 turns while sweeping; every pose within the limits, clear of the robot and the table.
  ExpectOnlyJ1Turns(plan.sweeping);
  ArmWorld w = ClosedPadsWorld(plan.base_pose);
  for (const JointTrajectory* t : {&plan.lowering, &plan.sweeping, &plan.backing, &plan.lifting}) {
    for (const JointVector& q : t->points) {
      EXPECT_TRUE(k.WithinLimits(q));
      EXPECT_FALSE(planner.Collision(q, w).has_value());
    }
  }
  // The pads come down in free space: the lowering clears every object.
  AddObjectBoxes(all, kTable, plan.base_pose, 0.025, 0.0, &w);
  for (const JointVector& q : plan.lowering.points) EXPECT_FALSE(planner.Collision(q, w).has_value());
}

TEST(ClusterSweep, NothingToGainOrNowhereToGoIsRefusedWithAReason) {
  const ArmKinematics k;
  const ArmMotionPlanner planner(k);
  EXPECT_FALSE(ChooseClusterSweep({}, kTable, EveryTenthOfARadian(), planner, kHome).ok);
  // Objects already out of the cluster region: nothing gains.
  const std::vector<ObjectEstimate> out = {Standing(0.25, 0.0, 0.09, ObjectShape::kBox, 0.0),
                                           Standing(-0.25, 0.05, 0.09, ObjectShape::kCylinder, 0.0)};
  const NudgePlan none = ChooseClusterSweep(out, kTable, EveryTenthOfARadian(), planner, kHome);
  EXPECT_FALSE(none.ok);
  EXPECT_FALSE(none.reason.empty());
  // No dock to sweep from.
  const Cluster c;
  const std::vector<ObjectEstimate> all = {c.purple, c.cyan, c.pink, c.white};
  EXPECT_FALSE(ChooseClusterSweep(all, kTable, {}, planner, kHome).ok);
}

TEST(ClusterSweepOptionsJson, ReadsFieldsKeepsDefaultsAndRejectsUnknownKeys) {
  ClusterSweepOptions o;
  std::string error;
  ASSERT_TRUE(LoadOptions(nlohmann::json::parse(R"({"rim_margin": 0.07, "max_arm_checks": 5})"), &o, &error)) << error;
  EXPECT_DOUBLE_EQ(o.rim_margin, 0.07);
  EXPECT_EQ(o.max_arm_checks, 5);
  EXPECT_DOUBLE_EQ(o.min_gain, ClusterSweepOptions{}.min_gain);
  EXPECT_FALSE(LoadOptions(nlohmann::json::parse(R"({"rim_marign": 0.07})"), &o, &error));
}

}  // namespace
}  // namespace youbot::autonomy::manipulation
