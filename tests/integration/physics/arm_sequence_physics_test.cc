// Pick and place through RobotIO in the default house: the base is teleported to the
// planner's dock pose at the easy table, object estimates come from the true poses (ground
// truth is fine here; perception has its own tests), and from then on only RobotIO is used:
// pick, stow (held 3 s), place. ArmSequence streams arm targets and gripper commands through SimRobotIO and reads the
// measured joints and finger gap, tick by tick. Each object is set down standing at a free
// spot of the same table; the truth must show it there, standing, and nothing on the floor.
#include <mujoco/mujoco.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include "server/autonomy/manipulation/arm_sequence.h"
#include "server/autonomy/manipulation/grasp_planner.h"
#include "sim/scenario/scenario.h"
#include "sim/sim_robot_io.h"
#include "sim/world/world.h"

namespace youbot::autonomy::manipulation {
namespace {

constexpr double kPi = 3.14159265358979323846;

class ArmSequencePhysicsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const sim::ScenarioResult r = sim::LoadScenarioFile(sim::DefaultScenarioPath());
    ASSERT_TRUE(r.scenario) << r.error;
    scenario_ = *r.scenario;
    std::string error;
    world_ = sim::World::Create(scenario_, &error);
    ASSERT_TRUE(world_) << error;
    io_ = std::make_unique<sim::SimRobotIO>(*world_);
    for (const sim::Table& t : scenario_.tables) {
      if (t.kind == sim::TableKind::kEasy) {
        table_ = {t.center, t.radius, t.height};
        table_name_ = t.name;
      }
    }
    ASSERT_FALSE(table_name_.empty());
  }

  // Moves the base to `pose` (world frame) at rest, as a test fixture may.
  void Teleport(const Eigen::Vector3d& pose) {
    const mjModel* m = world_->model();
    mjData* d = world_->mutable_data();
    const char* joints[3] = {"base_x", "base_y", "base_yaw"};
    for (int i = 0; i < 3; ++i) {
      const int j = mj_name2id(m, mjOBJ_JOINT, joints[i]);
      ASSERT_GE(j, 0);
      d->qpos[m->jnt_qposadr[j]] = pose[i];
      d->qvel[m->jnt_dofadr[j]] = 0.0;
    }
    mj_forward(m, d);
  }

  // Runs ticks until the sequence ends (bounded).
  SequenceState Run(ArmSequence* seq, double max_seconds) {
    const int ticks = static_cast<int>(max_seconds / sim::World::kControlPeriod);
    for (int i = 0; i < ticks && seq->state() == SequenceState::kRunning; ++i) {
      const SensorFrame& s = io_->Tick();
      CommandFrame c;
      seq->Tick(s, &c);
      io_->Command(c);
      io_->StepControlPeriod();
    }
    return seq->state();
  }

  perception::ObjectEstimate Estimate(const sim::ObjectTruth& o) const {
    perception::ObjectEstimate e;
    e.center = o.position;
    e.height = e.length = o.size.z();
    e.shape = o.shape == sim::ObjectShape::kCylinder ? perception::ObjectShape::kCylinder : perception::ObjectShape::kBox;
    const Eigen::Matrix3d r = o.orientation.toRotationMatrix();
    e.yaw = std::remainder(std::atan2(r(1, 0), r(0, 0)), kPi / 2);
    return e;
  }

  sim::Scenario scenario_;
  std::unique_ptr<sim::World> world_;
  std::unique_ptr<sim::SimRobotIO> io_;
  TableEstimate table_;
  std::string table_name_;
};

TEST_F(ArmSequencePhysicsTest, PicksAndPlacesEasyTableObjectsThroughRobotIo) {
  const ArmKinematics k;
  const ArmMotionPlanner planner(k);
  // Let the objects settle.
  for (int i = 0; i < 20; ++i) {
    io_->Tick();
    io_->StepControlPeriod();
  }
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
    const perception::ObjectEstimate estimate = Estimate(before);
    const Eigen::Vector3d base = DockPose(table_, DockBearing(table_, estimate));
    Teleport(base);
    const JointVector home = io_->Tick().arm.joints;
    const GraspPlan g = PlanGrasp(estimate, base, table_, planner, home);
    if (!g.ok) {
      std::printf("%s at %.2f m from the table centre: %s\n", before.name.c_str(),
                  (before.position.head<2>() - table_.center).norm(), g.reason.c_str());
      ++unreachable;
      continue;
    }
    ArmWorld arm_world;
    arm_world.robot = RobotBody();
    arm_world.tables.push_back({MapToBase(base, {table_.center.x(), table_.center.y(), 0}).head<2>(), table_.radius,
                                table_.height});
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
    for (int i = 0; i < 10; ++i) {
      io_->Tick();
      io_->StepControlPeriod();
    }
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
