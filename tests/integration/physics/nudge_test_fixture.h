// Test fixture for manipulation physics tests on a table of the default house: the world,
// SimRobotIO, the table as estimated (from the scenario), base teleports (a test fixture
// may), running ArmSequences tick by tick through RobotIO, and object estimates made from
// the true poses (ground truth is fine in tests; perception has its own).
#ifndef YOUBOT_TESTS_INTEGRATION_PHYSICS_NUDGE_TEST_FIXTURE_H_
#define YOUBOT_TESTS_INTEGRATION_PHYSICS_NUDGE_TEST_FIXTURE_H_

#include <mujoco/mujoco.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include "server/autonomy/manipulation/arm_sequence.h"
#include "server/autonomy/manipulation/grasp_planner.h"
#include "server/autonomy/manipulation/nudge_planner.h"
#include "sim/scenario/scenario.h"
#include "sim/sim_robot_io.h"
#include "sim/world/world.h"

namespace youbot::autonomy::manipulation {

class TableFixture : public ::testing::Test {
 protected:
  static constexpr double kPi = 3.14159265358979323846;

  void LoadDefaultHouse(sim::TableKind kind) {
    const sim::ScenarioResult r = sim::LoadScenarioFile(sim::DefaultScenarioPath());
    ASSERT_TRUE(r.scenario) << r.error;
    Load(*r.scenario, kind);
  }

  // A new world of `scenario`; table_ is its table of `kind`.
  void Load(const sim::Scenario& scenario, sim::TableKind kind) {
    scenario_ = scenario;
    table_name_.clear();
    io_.reset();  // it refers to the old world
    std::string error;
    world_ = sim::World::Create(scenario_, &error);
    ASSERT_TRUE(world_) << error;
    io_ = std::make_unique<sim::SimRobotIO>(*world_);
    for (const sim::Table& t : scenario_.tables) {
      if (t.kind == kind) {
        table_ = {t.center, t.radius, t.height};
        table_name_ = t.name;
      }
    }
    ASSERT_FALSE(table_name_.empty());
  }

  // Moves the base to `pose` (world frame) at rest.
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

  void Settle(int ticks) {
    for (int i = 0; i < ticks; ++i) {
      io_->Tick();
      io_->StepControlPeriod();
    }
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

  // The estimate perception would give at best: standing (tilt < 10 deg), lying (axis within
  // 10 deg of horizontal) or tilted.
  static perception::ObjectEstimate Estimate(const sim::ObjectTruth& o, double table_height) {
    perception::ObjectEstimate e;
    e.center = o.position;
    e.centroid = o.position;
    e.shape = o.shape == sim::ObjectShape::kCylinder ? perception::ObjectShape::kCylinder : perception::ObjectShape::kBox;
    const Eigen::Matrix3d r = o.orientation.toRotationMatrix();
    e.axis = r.col(2);
    if (e.axis.z() < 0) e.axis = -e.axis;
    e.tilt = o.tilt;
    e.length = o.size.z();
    if (o.tilt < 10 * kPi / 180) {
      e.posture = perception::ObjectPosture::kStanding;
      e.height = o.size.z();
      e.axis = Eigen::Vector3d::UnitZ();
      e.yaw = std::remainder(std::atan2(r(1, 0), r(0, 0)), kPi / 2);
      e.footprint = {o.size.x(), o.size.y()};
      e.footprint_yaw = e.yaw;
    } else if (o.tilt > 80 * kPi / 180) {
      e.posture = perception::ObjectPosture::kLying;
      e.height = o.size.x();
      e.axis.z() = 0;
      e.axis.normalize();
      e.yaw = std::remainder(std::atan2(e.axis.y(), e.axis.x()), kPi);
      // The footprint along the axis (FootprintGap and the arm's obstacles use it).
      e.footprint = {o.size.z(), o.size.x()};
      e.footprint_yaw = e.yaw;
    } else {
      e.posture = perception::ObjectPosture::kTilted;
      e.height = o.position.z() - table_height + 0.5 * o.size.z() * std::cos(o.tilt);
      e.footprint = {o.size.z() * std::sin(o.tilt) + o.size.x() * std::cos(o.tilt), o.size.y()};
      e.footprint_yaw = std::atan2(e.axis.y(), e.axis.x());
    }
    return e;
  }

  // Estimates of every object on the table, with their indices into the truth.
  std::vector<perception::ObjectEstimate> TableEstimates(std::vector<int>* indices) const {
    std::vector<perception::ObjectEstimate> out;
    const sim::GroundTruth truth = world_->Truth();
    for (size_t i = 0; i < truth.objects.size(); ++i) {
      if (truth.objects[i].on_table != table_name_) continue;
      out.push_back(Estimate(truth.objects[i], table_.height));
      indices->push_back(static_cast<int>(i));
    }
    return out;
  }

  // The arm's world at a base pose: the robot and this table.
  ArmWorld WorldAt(const Eigen::Vector3d& base) const {
    ArmWorld w;
    w.robot = RobotBody();
    w.tables.push_back({MapToBase(base, {table_.center.x(), table_.center.y(), 0}).head<2>(), table_.radius,
                        table_.height});
    return w;
  }

  // From the measured joints: to above the object, the nudge steps, then the arm straight up
  // (before the base moves); the arm's world from the plan's base pose.
  void RunNudge(const ArmMotionPlanner& planner, const NudgePlan& plan) {
    const MotionResult to_above = planner.JointMove(io_->Tick().arm.joints, plan.q_above, WorldAt(plan.base_pose));
    ASSERT_TRUE(to_above.ok) << to_above.error;
    ArmSequence nudge(NudgeSteps(plan, to_above.trajectory));
    ASSERT_EQ(Run(&nudge, 60.0), SequenceState::kDone) << nudge.error();
    const JointVector q = io_->Tick().arm.joints;
    const MotionResult up = planner.JointMove(q, {q[0], 0, 0, 0, 0}, WorldAt(plan.base_pose));
    ASSERT_TRUE(up.ok) << up.error;
    ArmStep rise;
    rise.kind = ArmStep::Kind::kTrajectory;
    rise.name = "up";
    rise.trajectory = up.trajectory;
    ArmSequence raise({rise});
    ASSERT_EQ(Run(&raise, 20.0), SequenceState::kDone) << raise.error();
    Settle(20);
  }

  double FromCentre(const Eigen::Vector3d& p) const { return (p.head<2>() - table_.center).norm(); }

  sim::Scenario scenario_;
  std::unique_ptr<sim::World> world_;
  std::unique_ptr<sim::SimRobotIO> io_;
  TableEstimate table_;
  std::string table_name_;
};

}  // namespace youbot::autonomy::manipulation

#endif  // YOUBOT_TESTS_INTEGRATION_PHYSICS_NUDGE_TEST_FIXTURE_H_
