// Grasp, placement and docking geometry on synthetic object estimates.
#include "server/autonomy/manipulation/grasp_planner.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include <gtest/gtest.h>

namespace youbot::autonomy::manipulation {
namespace {

constexpr double kPi = std::numbers::pi;
using perception::ObjectEstimate;
using perception::ObjectPosture;
using perception::ObjectShape;

const TableEstimate kTable{{2.0, 1.0}, 0.4, 0.185};

ObjectEstimate Standing(const Eigen::Vector2d& xy, double height, ObjectShape shape, double yaw) {
  ObjectEstimate o;
  o.center = {xy.x(), xy.y(), kTable.height + height / 2};
  o.height = o.length = height;
  o.shape = shape;
  o.yaw = yaw;
  o.posture = ObjectPosture::kStanding;
  return o;
}

ObjectEstimate Lying(const Eigen::Vector2d& xy, double length, double axis_yaw) {
  ObjectEstimate o;
  o.center = {xy.x(), xy.y(), kTable.height + 0.025};
  o.height = 0.05;
  o.length = length;
  o.axis = {std::cos(axis_yaw), std::sin(axis_yaw), 0.0};
  o.yaw = axis_yaw;
  o.shape = ObjectShape::kBox;
  o.posture = ObjectPosture::kLying;
  return o;
}

Eigen::Vector2d OnRay(double bearing, double radius) {
  return kTable.center + radius * Eigen::Vector2d(std::cos(bearing), std::sin(bearing));
}

// The object's pose in the base frame after the arm moves to q holding it as planned.
Eigen::Isometry3d ObjectAt(const ArmKinematics& k, const JointVector& q, const HeldObject& held) {
  return k.GraspFrame(q) * Eigen::Translation3d(held.center) * Eigen::Isometry3d(held.rotation);
}

TEST(Docking, SideOnAtTheStandoffWithTheArmOnTheRay) {
  const ArmGeometry arm;
  for (double bearing : {-2.5, -0.3, 0.0, 1.2, 3.0}) {
    const Eigen::Vector3d base = DockPose(kTable, bearing);
    const Eigen::Vector3d j1 = BaseToMap(base, {arm.j1[0], 0.0, 0.0});
    EXPECT_NEAR((j1.head<2>() - kTable.center).norm(), DockOptions{}.standoff, 1e-12);
    EXPECT_NEAR(WrapAngle(std::atan2(j1.y() - kTable.center.y(), j1.x() - kTable.center.x()) - bearing), 0.0, 1e-12);
    // The table centre is straight to the left of the j1 axis.
    const Eigen::Vector3d c = MapToBase(base, {kTable.center.x(), kTable.center.y(), 0.0});
    EXPECT_NEAR(c.x(), arm.j1[0], 1e-12);
    EXPECT_NEAR(c.y(), DockOptions{}.standoff, 1e-12);
    // The side of the base (half width 0.18) stays clear of the rim.
    EXPECT_GT(c.y() - 0.18 - kTable.radius, 0.02);
  }
}

TEST(Docking, BearingForABoxLinesTheArmPlaneUpWithAFace) {
  for (double yaw : {-0.7, -0.3, 0.0, 0.2, 0.5}) {
    const ObjectEstimate box = Standing(OnRay(1.0, 0.25), 0.06, ObjectShape::kBox, yaw);
    const double bearing = DockBearing(kTable, box);
    const Eigen::Vector2d j1 = OnRay(bearing, DockOptions{}.standoff);
    const Eigen::Vector2d u = (box.center.head<2>() - j1).normalized();
    const double m = std::min(std::fabs(u.dot(Eigen::Vector2d(std::cos(yaw), std::sin(yaw)))),
                              std::fabs(u.dot(Eigen::Vector2d(-std::sin(yaw), std::cos(yaw)))));
    EXPECT_LT(std::asin(m), DockOptions{}.alignment_tolerance) << "yaw " << yaw;
    EXPECT_LT(std::fabs(WrapAngle(bearing - 1.0)), DockOptions{}.bearing_search + 1e-9);
  }
  // A cylinder is approached on its own bearing.
  EXPECT_NEAR(DockBearing(kTable, Standing(OnRay(1.0, 0.25), 0.06, ObjectShape::kCylinder, 0.4)), 1.0, 1e-12);
}

TEST(GraspPlanner, TopDownGraspOfAStandingBoxClosesAcrossItsFaces) {
  const ArmKinematics k;
  const ArmMotionPlanner planner(k);
  const ObjectEstimate box = Standing(OnRay(0.7, 0.28), 0.05, ObjectShape::kBox, 0.3);
  const double bearing = DockBearing(kTable, box);
  EXPECT_LT(std::fabs(bearing - 0.7), DockOptions{}.bearing_search);
  const Eigen::Vector3d base = DockPose(kTable, bearing);
  const GraspPlan g = PlanGrasp(box, base, kTable, planner, {0, 0, 0, 0, 0});
  ASSERT_TRUE(g.ok) << g.reason;
  EXPECT_EQ(g.kind, GraspKind::kTopDown);
  EXPECT_GE(g.grasp.pitch, GraspOptions{}.min_top_pitch - 1e-9);
  const Eigen::Vector3d target = MapToBase(base, box.center);
  EXPECT_LT((k.Forward(g.q_grasp).position.head<2>() - target.head<2>()).norm(), 1e-6);
  EXPECT_NEAR(k.Forward(g.q_grasp).position.z(), kTable.height + 0.05 - GraspOptions{}.grip_depth, 1e-6);
  EXPECT_NEAR(k.Forward(g.q_lift).position.z() - k.Forward(g.q_grasp).position.z(), GraspOptions{}.lift_height, 1e-6);
  // The approach comes along the gripper axis.
  const Eigen::Isometry3d gf = k.GraspFrame(g.q_grasp);
  EXPECT_LT((k.Forward(g.q_pre).position - (gf.translation() - GraspOptions{}.approach_distance * gf.linear().col(2)))
                .norm(),
            1e-6);
  // The pads face two faces of the box (normals at yaw 0.3 and 0.3 + 90 deg, map frame).
  const Eigen::Vector3d y = gf.linear().col(1);
  const double a = 0.3 - base.z();
  const double along = std::max(std::fabs(y.dot(Eigen::Vector3d(std::cos(a), std::sin(a), 0))),
                                std::fabs(y.dot(Eigen::Vector3d(-std::sin(a), std::cos(a), 0))));
  EXPECT_GE(along, std::cos(GraspOptions{}.max_face_misalignment));
  EXPECT_NEAR(g.width, 0.05, 1e-12);
  EXPECT_LE(g.opening_needed, GraspOptions{}.max_opening);
  // The trajectories join up: pre -> grasp -> lift.
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(g.approach.points.front()[i], g.q_pre[i], 1e-12);
    EXPECT_NEAR(g.approach.points.back()[i], g.lifting.points.front()[i], 1e-12);
  }
  // The recorded object pose in the grasp frame puts it back where it was.
  EXPECT_LT((ObjectAt(k, g.q_grasp, g.held).translation() - target).norm(), 1e-6);
}

TEST(GraspPlanner, TallCylinderIsGrippedBelowItsTop) {
  const ArmKinematics k;
  const ArmMotionPlanner planner(k);
  const double bearing = -1.0;
  const Eigen::Vector3d base = DockPose(kTable, bearing);
  // The yaw a cylinder's estimate carries means nothing: the fingers close across the arm
  // plane (no wrist roll; rolling a pitched gripper grips a chord and the object slips out),
  // and the palm check uses the round outline.
  const ObjectEstimate cyl = Standing(OnRay(bearing, 0.25), 0.10, ObjectShape::kCylinder, 0.7);
  const GraspPlan g = PlanGrasp(cyl, base, kTable, planner, {0, 0, 0, 0, 0});
  ASSERT_TRUE(g.ok) << g.reason;
  EXPECT_NEAR(g.grasp.roll, 0.0, 1e-12);
  EXPECT_NEAR(k.Forward(g.q_grasp).position.z(), kTable.height + 0.10 - GraspOptions{}.grip_depth, 1e-6);
  // Every sample of the approach is free of the table and the robot.
  ArmWorld world;
  world.robot = RobotBody();
  world.tables.push_back({MapToBase(base, {kTable.center.x(), kTable.center.y(), 0}).head<2>(), 0.4, 0.185});
  for (const JointVector& q : g.approach.points) EXPECT_FALSE(planner.Collision(q, world).has_value());
}

TEST(GraspPlanner, TallBoxAtTheEdgeOfTheReachIsLiftedWhilePulledIn) {
  const ArmKinematics k;
  const ArmMotionPlanner planner(k);
  // 0.18 m from the centre, 0.44 m from the arm: straight up 10 cm is out of reach.
  const ObjectEstimate box = Standing(OnRay(0.0, 0.18), 0.10, ObjectShape::kBox, 0.0);
  const Eigen::Vector3d base = DockPose(kTable, DockBearing(kTable, box));
  const GraspPlan g = PlanGrasp(box, base, kTable, planner, {0, 0, 0, 0, 0});
  ASSERT_TRUE(g.ok) << g.reason;
  const GripperPose at = k.Forward(g.q_grasp), up = k.Forward(g.q_lift);
  EXPECT_NEAR(up.position.z() - at.position.z(), GraspOptions{}.lift_height, 1e-6);
  const Eigen::Vector2d j1(k.geometry().j1[0], k.geometry().j1[1]);
  EXPECT_NEAR((at.position.head<2>() - j1).norm() - (up.position.head<2>() - j1).norm(), GraspOptions{}.lift_pull, 1e-6);
  // The first part of the lift is straight up, clear of the table.
  for (const JointVector& q : g.lifting.points) {
    const Eigen::Vector3d p = k.Forward(q).position;
    if (p.z() < at.position.z() + GraspOptions{}.lift_clear - 1e-6) {
      EXPECT_LT((p.head<2>() - at.position.head<2>()).norm(), 1e-3);
    }
  }
}

TEST(GraspPlanner, ObjectsOutOfReachAndTiltedOnesAreReported) {
  const ArmKinematics k;
  const ArmMotionPlanner planner(k);
  const double bearing = 0.0;
  const Eigen::Vector3d base = DockPose(kTable, bearing);
  // Far side of the table.
  const GraspPlan far = PlanGrasp(Standing(OnRay(bearing, -0.3), 0.06, ObjectShape::kBox, 0.0), base, kTable,
                                  planner, {0, 0, 0, 0, 0});
  EXPECT_FALSE(far.ok);
  EXPECT_NE(far.reason.find("no feasible grasp"), std::string::npos) << far.reason;
  ObjectEstimate tilted = Standing(OnRay(bearing, 0.3), 0.08, ObjectShape::kBox, 0.0);
  tilted.posture = ObjectPosture::kTilted;
  const GraspPlan t = PlanGrasp(tilted, base, kTable, planner, {0, 0, 0, 0, 0});
  EXPECT_FALSE(t.ok);
  EXPECT_NE(t.reason.find("tilted"), std::string::npos);
}

TEST(GraspPlanner, HeldCheckComparesTheFingerGapWithTheWidth) {
  GraspPlan plan;
  plan.width = 0.05;
  EXPECT_TRUE(IsHeld(0.049, plan));
  EXPECT_TRUE(IsHeld(0.055, plan));
  EXPECT_FALSE(IsHeld(0.002, plan));   // closed on nothing
  EXPECT_FALSE(IsHeld(0.082, plan));   // never closed
}

// Places the grasped object at `spot` with PlanPlace (PlanStandUp with `stand_up`) and checks
// it ends upright there, its bottom place_clearance above the table.
void ExpectPlacedUpright(const ArmMotionPlanner& planner, const GraspPlan& g, const Eigen::Vector2d& spot,
                         const Eigen::Vector3d& base, bool stand_up = false) {
  const ArmKinematics& k = planner.kinematics();
  const PlacePlan p = stand_up ? PlanStandUp(g, spot, base, kTable, planner, g.q_lift)
                               : PlanPlace(g, spot, base, kTable, planner, g.q_lift);
  ASSERT_TRUE(p.ok) << p.reason;
  const Eigen::Isometry3d object = ObjectAt(k, p.q_place, g.held);
  const Eigen::Vector3d axis = object.linear() * (g.held.rotation.transpose() * g.axis_in_gripper);
  EXPECT_GT(std::fabs(axis.z()), 1 - 1e-6) << "axis " << axis.transpose();
  const Eigen::Vector3d at = BaseToMap(base, object.translation());
  EXPECT_LT((at.head<2>() - spot).norm(), 1e-5);
  EXPECT_NEAR(at.z() - g.object_length / 2, kTable.height + GraspOptions{}.place_clearance, 1e-5);
  // Retreat: back along the gripper axis when it points down, else straight up.
  const Eigen::Isometry3d pf = k.GraspFrame(p.q_place);
  const Eigen::Vector3d axis_g = pf.linear().col(2);
  const Eigen::Vector3d back = axis_g.z() < -0.5 ? Eigen::Vector3d(-axis_g) : Eigen::Vector3d::UnitZ();
  EXPECT_LT((k.Forward(p.q_retreat).position - (pf.translation() + GraspOptions{}.approach_distance * back)).norm(),
            1e-6);
}

TEST(GraspPlanner, StandingObjectIsPlacedStandingAtTheSpot) {
  const ArmKinematics k;
  const ArmMotionPlanner planner(k);
  const double bearing = 2.0;
  const Eigen::Vector3d base = DockPose(kTable, bearing);
  const GraspPlan g = PlanGrasp(Standing(OnRay(bearing, 0.30), 0.08, ObjectShape::kCylinder, 0.0), base, kTable,
                                planner, {0, 0, 0, 0, 0});
  ASSERT_TRUE(g.ok) << g.reason;
  ExpectPlacedUpright(planner, g, OnRay(bearing + 0.3, 0.28), base);
}

TEST(GraspPlanner, LyingBoxIsGraspedAcrossItsAxis) {
  const ArmKinematics k;
  const ArmMotionPlanner planner(k);
  const double bearing = 0.4;
  int planned = 0;
  for (double axis_yaw : {0.0, 0.6, 1.5, -0.9}) {
    const ObjectEstimate lying = Lying(OnRay(bearing, 0.34), 0.10, axis_yaw);
    const Eigen::Vector3d base = DockPose(kTable, DockBearing(kTable, lying));
    const GraspPlan g = PlanGrasp(lying, base, kTable, planner, {0, 0, 0, 0, 0});
    ASSERT_TRUE(g.ok) << "axis yaw " << axis_yaw << ": " << g.reason;
    // The fingers close across the axis.
    const Eigen::Vector3d y = k.GraspFrame(g.q_grasp).linear().col(1);
    const Eigen::Vector3d axis_base = Eigen::AngleAxisd(-base.z(), Eigen::Vector3d::UnitZ()) * lying.axis;
    EXPECT_LT(std::fabs(y.dot(axis_base)), std::sin(DockOptions{}.alignment_tolerance + 0.01));
    EXPECT_NEAR(g.object_length, 0.10, 1e-12);
    // The palm clears the object: the grasp centre moves along the axis if it must.
    EXPECT_LE(std::fabs((MapToBase(base, lying.center) - k.Forward(g.q_grasp).position).head<2>().norm()), 0.05);
    // Standing it up turns the gripper a half turn about its axis: beyond j5's range for
    // PlanPlace (reported), within it with the arm leaning back over its own axis.
    const Eigen::Vector2d spot = OnRay(DockBearing(kTable, lying) + 0.3, 0.32);
    const PlacePlan p = PlanPlace(g, spot, base, kTable, planner, g.q_lift);
    EXPECT_FALSE(p.ok);
    EXPECT_NE(p.reason.find("joint limits"), std::string::npos) << p.reason;
    ExpectPlacedUpright(planner, g, spot, base, true);
    ++planned;
  }
  EXPECT_EQ(planned, 4);
}

TEST(GraspPlanner, StowCarriesTheObjectUprightOverTheBaseClearOfIt) {
  const ArmKinematics k;
  const ArmMotionPlanner planner(k);
  const double bearing = 2.0;
  const Eigen::Vector3d base = DockPose(kTable, bearing);
  for (double height : {0.06, 0.12}) {
    const GraspPlan g = PlanGrasp(Standing(OnRay(bearing, 0.28), height, ObjectShape::kCylinder, 0.0), base, kTable,
                                  planner, {0, 0, 0, 0, 0});
    ASSERT_TRUE(g.ok) << g.reason;
    const MotionResult stow = PlanStow(g, planner, g.q_lift);
    ASSERT_TRUE(stow.ok) << stow.error;
    const JointVector q = stow.trajectory.points.back();
    EXPECT_NEAR(q[0], 0.0, 1e-9);  // arm turned forward
    const Eigen::Isometry3d object = ObjectAt(k, q, g.held);
    EXPECT_GT(object.linear().col(2).z(), 1 - 1e-6);  // still upright
    // Ahead of the base centre, its bottom above the deck (the probes keep it off the
    // lidar and the base with a margin).
    EXPECT_GT(object.translation().x(), 0.0);
    EXPECT_GT(object.translation().z() - height / 2, 0.15);
    ArmWorld world;
    world.robot = RobotBody();
    for (int n = 0; n <= 100; ++n) {
      EXPECT_FALSE(planner.Collision(stow.trajectory.Sample(stow.trajectory.duration() * n / 100), world, g.held));
    }
  }
}

TEST(GraspPlanner, RanksTheMostFreeGraspableObjectFirst) {
  const ArmKinematics k;
  const ArmMotionPlanner planner(k);
  std::vector<ObjectEstimate> objects = {
      Standing(OnRay(0.0, 0.28), 0.08, ObjectShape::kCylinder, 0.0),          // 0: touching 1
      Standing(OnRay(0.0, 0.28) + Eigen::Vector2d(0, 0.055), 0.08, ObjectShape::kCylinder, 0.0),  // 1
      Standing(OnRay(2.5, 0.30), 0.06, ObjectShape::kBox, 0.2),               // 2: alone
      Standing(OnRay(-2.0, 0.03), 0.06, ObjectShape::kCylinder, 0.0),         // 3: at the centre
      Standing(OnRay(-1.0, 0.30), 0.10, ObjectShape::kCylinder, 0.0),         // 4: alone
  };
  const std::vector<ObjectChoice> r = RankObjects(objects, kTable, planner, {0, 0, 0, 0, 0});
  ASSERT_EQ(r.size(), objects.size());
  // Graspable first, most free first.
  ASSERT_TRUE(r[0].graspable) << r[0].reason;
  ASSERT_TRUE(r[1].graspable) << r[1].reason;
  EXPECT_TRUE((r[0].index == 2 || r[0].index == 4) && (r[1].index == 2 || r[1].index == 4));
  EXPECT_GE(r[0].clearance, r[1].clearance);
  for (size_t i = 2; i < r.size(); ++i) {
    EXPECT_FALSE(r[i].graspable) << r[i].index;
    if (r[i].index == 0 || r[i].index == 1) {
      EXPECT_NE(r[i].reason.find("too close"), std::string::npos);
      EXPECT_LT(r[i].clearance, 0.03);
    }
    if (r[i].index == 3) {
      EXPECT_NE(r[i].reason.find("no feasible grasp"), std::string::npos) << r[i].reason;
    }
  }
  // The plan of a chosen object is made from its dock pose.
  EXPECT_TRUE(r[0].plan.ok);
  EXPECT_LT((r[0].dock - DockPose(kTable, r[0].bearing)).norm(), 1e-12);
}

// Nearer a neighbour than min_clearance (3 cm), an object is still graspable when the
// grasp passes the neighbour: the fully open pads stand beside the object across the arm
// plane, so a neighbour 25 mm beyond it (farther from the robot, along the arm plane)
// leaves them room, one 25 mm beside it across the plane does not.
TEST(GraspPlanner, AnObjectNearANeighbourIsGraspableWhenTheGraspPassesIt) {
  const ArmKinematics k;
  const ArmMotionPlanner planner(k);
  const double diameter = 0.05, gap = 0.025;
  const Eigen::Vector2d at = OnRay(0.0, 0.26);  // the arm plane runs along the ray; the robot is at +x
  for (const bool beyond : {true, false}) {
    const Eigen::Vector2d offset =
        beyond ? Eigen::Vector2d(-(diameter + gap), 0.0) : Eigen::Vector2d(0.0, diameter + gap);
    const std::vector<ObjectEstimate> objects = {Standing(at, 0.08, ObjectShape::kCylinder, 0.0),
                                                 Standing(at + offset, 0.08, ObjectShape::kCylinder, 0.0)};
    const std::vector<ObjectChoice> r = RankObjects(objects, kTable, planner, {0, 0, 0, 0, 0});
    const auto it = std::find_if(r.begin(), r.end(), [](const ObjectChoice& c) { return c.index == 0; });
    ASSERT_NE(it, r.end());
    EXPECT_NEAR(it->clearance, gap, 1e-3);
    if (beyond) {
      EXPECT_TRUE(it->graspable) << it->reason << " / " << it->plan.reason;
    } else {
      EXPECT_FALSE(it->graspable);
      EXPECT_NE(it->reason.find("too close"), std::string::npos) << it->reason;
    }
  }
}

TEST(Placement, CandidatesAreSpacedAndOnTheTable) {
  const PlacementOptions o;
  const std::vector<Eigen::Vector2d> c = PlacementCandidates(kTable, o);
  ASSERT_GE(c.size(), 10u);
  for (size_t i = 0; i < c.size(); ++i) {
    EXPECT_LE((c[i] - kTable.center).norm(), kTable.radius - o.rim_margin + 1e-9);
    for (size_t j = i + 1; j < c.size(); ++j) EXPECT_GE((c[i] - c[j]).norm(), o.spacing - 1e-9) << i << " " << j;
  }
}

TEST(Placement, SpotsChosenOneAfterAnotherStayClearOfThePlacedOnes) {
  const PlacementOptions o;
  const Eigen::Vector2d reference = OnRay(0.5, 0.62);
  std::vector<Eigen::Vector2d> placed;
  // One object placed by hand off the candidate grid.
  placed.push_back(OnRay(0.45, 0.30));
  for (int n = 0; n < 8; ++n) {
    const auto spot = ChoosePlacementSpot(kTable, placed, reference, o);
    ASSERT_TRUE(spot.has_value()) << n;
    for (const Eigen::Vector2d& p : placed) EXPECT_GE((*spot - p).norm(), o.spacing - 1e-9);
    EXPECT_LE((*spot - kTable.center).norm(), kTable.radius - o.rim_margin + 1e-9);
    // Nearest the reference among the free candidates.
    for (const Eigen::Vector2d& c : PlacementCandidates(kTable, o)) {
      bool free = true;
      for (const Eigen::Vector2d& p : placed) free = free && (c - p).norm() >= o.spacing - 1e-9;
      if (free) {
        EXPECT_GE((c - reference).norm(), (*spot - reference).norm() - 1e-12);
      }
    }
    placed.push_back(*spot);
  }
  // The first spots are on the robot's side of the table.
  EXPECT_LT((placed[1] - reference).norm(), 0.45);
  // A full table has no spot left.
  const std::vector<Eigen::Vector2d> all = PlacementCandidates(kTable, o);
  EXPECT_FALSE(ChoosePlacementSpot(kTable, all, reference, o).has_value());
}


// Carrying a held object over the target table to the spot (stow -> above the spot) with
// another object standing on the table: the move must keep the object as it was picked and
// keep held_margin from the table. The seed-10 run through the server (mode NONE) turned a
// held box upside down here: the direct move hit the other object and the fallback went
// through the straight-up retract pose (pitch 0); the box slid out. In a seed-1 run
// (GPS_ALWAYS) a held box swung in low over the rim, caught it and fell off the table.
TEST(GraspPlanner, CarryOverTheSpotKeepsTheObjectUprightAndClearOfTheTable) {
  const ArmKinematics k;
  const ArmMotionPlanner planner(k);
  const double bearing = 2.0;
  const Eigen::Vector3d base = DockPose(kTable, bearing);
  const PlacementOptions spacing{0.08, 0.14};
  int moves = 0, detours = 0;
  for (double height : {0.06, 0.14}) {
    const GraspPlan g = PlanGrasp(Standing(OnRay(bearing + 0.1, 0.28), height, ObjectShape::kBox, bearing), base,
                                  kTable, planner, {0, 0, 0, 0, 0});
    ASSERT_TRUE(g.ok) << g.reason;
    const MotionResult stow = PlanStow(g, planner, g.q_lift);
    ASSERT_TRUE(stow.ok) << stow.error;
    const JointVector q0 = stow.trajectory.points.back();
    for (double target_bearing : {-2.0, 0.5}) {
      const Eigen::Vector3d at = DockPose(kTable, target_bearing);
      const Eigen::Vector2d centre = MapToBase(at, {kTable.center.x(), kTable.center.y(), 0}).head<2>();
      for (const Eigen::Vector2d& spot : PlacementCandidates(kTable, spacing)) {
        const PlacePlan p = PlanPlace(g, spot, at, kTable, planner, q0);
        if (!p.ok) continue;
        for (const Eigen::Vector2d& other : PlacementCandidates(kTable, spacing)) {
          if ((other - spot).norm() < spacing.spacing - 0.01) continue;
          ArmWorld world;
          world.robot = RobotBody();
          world.tables.push_back({centre, kTable.radius, kTable.height});
          ObstacleBox box;
          box.center = MapToBase(at, {other.x(), other.y(), kTable.height + 0.07});
          box.half = {0.035, 0.035, 0.07};
          world.boxes.push_back(box);
          const MotionResult m = planner.JointMove(q0, p.q_above, world, g.held);
          if (!m.ok) continue;
          ++moves;
          double direct = planner.options().min_duration;
          for (int i = 0; i < 5; ++i) {
            direct = std::max(direct, std::fabs(p.q_above[i] - q0[i]) / planner.options().joint_speed[i]);
          }
          detours += m.trajectory.duration() > direct + 0.1 ? 1 : 0;
          for (int n = 0; n <= 100; ++n) {
            const JointVector q = m.trajectory.Sample(m.trajectory.duration() * n / 100);
            const Eigen::Vector3d axis = k.GraspFrame(q).linear() * g.axis_in_gripper;
            ASSERT_LT(std::acos(std::clamp(axis.z(), -1.0, 1.0)), 0.02)
                << "height " << height << " spot " << spot.transpose() << " other " << other.transpose() << " at "
                << n;
            const Eigen::Isometry3d object =
                k.GraspFrame(q) * Eigen::Translation3d(g.held.center) * Eigen::Isometry3d(g.held.rotation);
            for (int c = 0; c < 8; ++c) {
              const Eigen::Vector3d h = g.held.half;
              const Eigen::Vector3d corner =
                  object * Eigen::Vector3d((c & 1) ? h.x() : -h.x(), (c & 2) ? h.y() : -h.y(), (c & 4) ? h.z() : -h.z());
              const double radial = (corner.head<2>() - centre).norm() - kTable.radius;
              const double gap = radial > 0 ? std::hypot(radial, std::max(0.0, corner.z() - kTable.height))
                                            : corner.z() - kTable.height;
              ASSERT_GT(gap, planner.options().held_margin - 0.003)
                  << "height " << height << " spot " << spot.transpose() << " at " << n;
            }
          }
        }
      }
    }
  }
  // Most moves go straight; some need the detour over the other object.
  EXPECT_GT(moves, 150);
  EXPECT_GT(detours, 0);
}
}  // namespace
}  // namespace youbot::autonomy::manipulation
