// Pick and place through RobotIO in the default house: the base is teleported to the
// planner's dock pose at the easy table, object estimates come from the true poses (ground
// truth is fine here; perception has its own tests), and from then on only RobotIO is used:
// pick, stow (held 3 s), place. ArmSequence streams arm targets and gripper commands through SimRobotIO and reads the
// measured joints and finger gap, tick by tick. Each object is set down standing at a free
// spot of the same table; the truth must show it there, standing, and nothing on the floor.
#include <cmath>
#include <cstdio>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include "server/autonomy/manipulation/arm_sequence.h"
#include "server/autonomy/manipulation/grasp_planner.h"
#include "tests/integration/physics/nudge_test_fixture.h"

namespace youbot::autonomy::manipulation {
namespace {

class ArmSequencePhysicsTest : public TableFixture {
 protected:
  void SetUp() override { LoadDefaultHouse(sim::TableKind::kEasy); }
};

TEST_F(ArmSequencePhysicsTest, PicksAndPlacesEasyTableObjectsThroughRobotIo) {
  const ArmKinematics k;
  const ArmMotionPlanner planner(k);
  Settle(20);  // let the objects settle
  const sim::GroundTruth start = world_->Truth();
  std::vector<Eigen::Vector2d> occupied;
  std::vector<int> candidates;
  for (size_t i = 0; i < start.objects.size(); ++i) {
    if (start.objects[i].on_table != table_name_) continue;
    occupied.push_back(start.objects[i].position.head<2>());
    candidates.push_back(static_cast<int>(i));
  }
  ASSERT_GE(candidates.size(), 2u);
  int moved = 0, unreachable = 0;
  for (int index : candidates) {
    const sim::ObjectTruth before = world_->Truth().objects[index];
    const perception::ObjectEstimate estimate = Estimate(before, table_.height);
    const Eigen::Vector3d base = DockPose(table_, DockBearing(table_, estimate));
    Teleport(base);
    const JointVector home = io_->Tick().arm.joints;
    const GraspPlan g = PlanGrasp(estimate, base, table_, planner, home);
    if (!g.ok) {
      std::printf("%s at %.2f m from the table centre: %s\n", before.name.c_str(),
                  FromCentre(before.position), g.reason.c_str());
      ++unreachable;
      continue;
    }
    const ArmWorld arm_world = WorldAt(base);
    const MotionResult to_pre = planner.JointMove(home, g.q_pre, arm_world);
    ASSERT_TRUE(to_pre.ok) << to_pre.error;
    ArmSequence pick(PickSteps(g, to_pre.trajectory));
    ASSERT_EQ(Run(&pick, 60.0), SequenceState::kDone) << before.name << ": " << pick.error();
    const double lifted = world_->Truth().objects[index].position.z() - before.position.z();
    EXPECT_GT(lifted, 0.09) << before.name;
    // Stow for the drive and hold it there a while.
    const MotionResult stow = PlanStow(g, planner, io_->Tick().arm.joints);
    ASSERT_TRUE(stow.ok) << stow.error;
    ArmStep hold;
    hold.kind = ArmStep::Kind::kWait;
    hold.name = "hold stowed";
    hold.seconds = 3.0;
    ArmStep check;
    check.kind = ArmStep::Kind::kCheckHeld;
    check.name = "still held";
    check.grasp = g;
    ArmStep to_stow;
    to_stow.kind = ArmStep::Kind::kTrajectory;
    to_stow.name = "stow";
    to_stow.trajectory = stow.trajectory;
    ArmSequence carry({to_stow, hold, check});
    ASSERT_EQ(Run(&carry, 30.0), SequenceState::kDone) << before.name << ": " << carry.error();
    EXPECT_LT(world_->Truth().objects[index].tilt, 10 * kPi / 180) << before.name << " tilts in the stow pose";

    // A free spot, clear of every object (including where this one stood).
    std::vector<Eigen::Vector2d> avoid = occupied;
    const Eigen::Vector2d j1 = BaseToMap(base, {k.geometry().j1[0], 0, 0}).head<2>();
    std::optional<PlacePlan> place;
    Eigen::Vector2d spot = Eigen::Vector2d::Zero();
    for (int attempt = 0; attempt < 16 && !place; ++attempt) {
      const auto s = ChoosePlacementSpot(table_, avoid, j1);
      if (!s) break;
      PlacePlan p = PlanPlace(g, *s, base, table_, planner, stow.trajectory.points.back());
      if (p.ok) {
        place = p;
        spot = *s;
      } else {
        avoid.push_back(*s);
      }
    }
    ASSERT_TRUE(place.has_value()) << before.name;
    const JointVector now = io_->Tick().arm.joints;
    const MotionResult to_above = planner.JointMove(now, place->q_above, arm_world, g.held);
    ASSERT_TRUE(to_above.ok) << to_above.error;
    const MotionResult away = planner.JointMove(place->q_retreat, {place->q_retreat[0], 0, 0, 0, 0}, arm_world);
    ASSERT_TRUE(away.ok) << away.error;
    ArmSequence put(PlaceSteps(*place, to_above.trajectory, away.trajectory));
    ASSERT_EQ(Run(&put, 60.0), SequenceState::kDone) << before.name << ": " << put.error();
    Settle(10);
    const sim::ObjectTruth after = world_->Truth().objects[index];
    const double error = (after.position.head<2>() - spot).norm();
    std::printf("%s: %s grasp at pitch %.0f deg, lifted %.1f mm, placed %.1f mm from the spot, tilt %.2f deg\n",
                before.name.c_str(), ToString(g.kind), g.grasp.pitch * 180 / kPi, lifted * 1e3, error * 1e3,
                after.tilt * 180 / kPi);
    EXPECT_EQ(after.on_table, table_name_) << before.name;
    EXPECT_LT(after.tilt, 10 * kPi / 180) << before.name;
    EXPECT_LT(error, 0.02) << before.name;
    // Its new place is occupied, its old one free.
    for (Eigen::Vector2d& p : occupied) {
      if ((p - before.position.head<2>()).norm() < 1e-9) p = after.position.head<2>();
    }
    ++moved;
  }
  for (const sim::ObjectTruth& o : world_->Truth().objects) EXPECT_FALSE(o.on_floor) << o.name;
  std::printf("moved %d of %zu objects, %d out of the arm's reach from the side dock, sim time %.1f s\n", moved,
              candidates.size(), unreachable, world_->time());
  // The default house's easy table has one object 5 cm from its centre: beyond the arm's
  // reach (0.51 m from j1 at table height; j1 is at least 0.55 m from the centre).
  EXPECT_GE(moved, 4);
}

}  // namespace
}  // namespace youbot::autonomy::manipulation
