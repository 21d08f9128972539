// Nudge through RobotIO in the default house: the easy table's object 5 cm from the centre
// is out of the arm's reach from every side-on dock. The base is teleported to the
// planner's front-on nudge dock (a test fixture may), object estimates come from the true
// poses (ground truth is fine here; perception has its own tests), and from then on only
// RobotIO is used: the nudge steps run through SimRobotIO. The truth must show the object
// moved into graspable range, standing, still on the table, nothing else disturbed; then,
// from the side-on grasp dock, the pick must succeed.
#include <mujoco/mujoco.h>

#include <cmath>
#include <cstdio>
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
namespace {

constexpr double kPi = 3.14159265358979323846;

class NudgePhysicsTest : public ::testing::Test {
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

  perception::ObjectEstimate Estimate(const sim::ObjectTruth& o) const {
    perception::ObjectEstimate e;
    e.center = o.position;
    e.centroid = o.position;
    e.height = e.length = o.size.z();
    e.shape = o.shape == sim::ObjectShape::kCylinder ? perception::ObjectShape::kCylinder : perception::ObjectShape::kBox;
    const Eigen::Matrix3d r = o.orientation.toRotationMatrix();
    e.yaw = std::remainder(std::atan2(r(1, 0), r(0, 0)), kPi / 2);
    return e;
  }

  // Estimates of every object on the easy table; `index` gets the one nearest the centre.
  std::vector<perception::ObjectEstimate> TableEstimates(std::vector<int>* indices) const {
    std::vector<perception::ObjectEstimate> out;
    const sim::GroundTruth truth = world_->Truth();
    for (size_t i = 0; i < truth.objects.size(); ++i) {
      if (truth.objects[i].on_table != table_name_) continue;
      out.push_back(Estimate(truth.objects[i]));
      indices->push_back(static_cast<int>(i));
    }
    return out;
  }

  ArmWorld WorldAt(const Eigen::Vector3d& base) const {
    ArmWorld w;
    w.robot = RobotBody();
    w.tables.push_back({MapToBase(base, {table_.center.x(), table_.center.y(), 0}).head<2>(), table_.radius,
                        table_.height});
    return w;
  }

  sim::Scenario scenario_;
  std::unique_ptr<sim::World> world_;
  std::unique_ptr<sim::SimRobotIO> io_;
  TableEstimate table_;
  std::string table_name_;
};

TEST_F(NudgePhysicsTest, NudgesTheCentreObjectOutwardsThenPicksIt) {
  const ArmKinematics k;
  const ArmMotionPlanner planner(k);
  Settle(20);
  std::vector<int> indices;
  std::vector<perception::ObjectEstimate> estimates = TableEstimates(&indices);
  ASSERT_GE(estimates.size(), 2u);
  // The object nearest the table centre.
  size_t target = 0;
  for (size_t i = 0; i < estimates.size(); ++i) {
    if ((estimates[i].center.head<2>() - table_.center).norm() <
        (estimates[target].center.head<2>() - table_.center).norm()) {
      target = i;
    }
  }
  const int index = indices[target];
  const sim::GroundTruth start = world_->Truth();
  const sim::ObjectTruth before = start.objects[index];
  const double d0 = (before.position.head<2>() - table_.center).norm();
  ASSERT_LT(d0, 0.1) << "the default house has an object near the easy table's centre";
  std::vector<perception::ObjectEstimate> others;
  for (size_t i = 0; i < estimates.size(); ++i) {
    if (i != target) others.push_back(estimates[i]);
  }
  // Out of reach before: no grasp from its side-on dock.
  const Eigen::Vector3d grasp_dock0 = DockPose(table_, DockBearing(table_, estimates[target]));
  Teleport(grasp_dock0);
  const JointVector home = io_->Tick().arm.joints;
  EXPECT_FALSE(PlanGrasp(estimates[target], grasp_dock0, table_, planner, home).ok);

  const NudgePlan plan = ChooseNudge(estimates[target], others, table_, planner, home);
  ASSERT_TRUE(plan.ok) << plan.reason;
  Teleport(plan.base_pose);
  Settle(5);
  const JointVector now = io_->Tick().arm.joints;
  const MotionResult to_above = planner.JointMove(now, plan.q_above, WorldAt(plan.base_pose));
  ASSERT_TRUE(to_above.ok) << to_above.error;
  ArmSequence nudge(NudgeSteps(plan, to_above.trajectory));
  ASSERT_EQ(Run(&nudge, 60.0), SequenceState::kDone) << nudge.error();
  // Arm back up before the base moves.
  const JointVector after_nudge = io_->Tick().arm.joints;
  const MotionResult up = planner.JointMove(after_nudge, {after_nudge[0], 0, 0, 0, 0}, WorldAt(plan.base_pose));
  ASSERT_TRUE(up.ok) << up.error;
  ArmStep rise;
  rise.kind = ArmStep::Kind::kTrajectory;
  rise.name = "up";
  rise.trajectory = up.trajectory;
  ArmSequence raise({rise});
  ASSERT_EQ(Run(&raise, 20.0), SequenceState::kDone) << raise.error();
  Settle(20);

  const sim::GroundTruth mid = world_->Truth();
  const sim::ObjectTruth pushed = mid.objects[index];
  const double d1 = (pushed.position.head<2>() - table_.center).norm();
  const double predicted = (pushed.position.head<2>() - plan.expected.center.head<2>()).norm();
  std::printf("%s: %.3f m -> %.3f m from the table centre (planned %.3f m; %.1f mm from the prediction), "
              "tilt %.2f deg, pitch %.0f deg, sweep %.1f deg, push height %.1f mm above the table\n",
              before.name.c_str(), d0, d1, plan.expected_distance, predicted * 1e3, pushed.tilt * 180 / kPi,
              plan.pitch * 180 / kPi, plan.sweep * 180 / kPi, (plan.push_height - table_.height) * 1e3);
  {
    const Eigen::Vector3d j1 = BaseToMap(plan.base_pose, {k.geometry().j1[0], 0, 0});
    const auto polar = [&](const Eigen::Vector3d& p) {
      const Eigen::Vector2d d = p.head<2>() - j1.head<2>();
      return Eigen::Vector2d(d.norm(), std::atan2(d.y(), d.x()));
    };
    const Eigen::Vector2d a = polar(before.position), b = polar(pushed.position), e = polar(plan.expected.center);
    std::printf("about j1: radius %.3f -> %.3f m (planned %.3f), turned %.1f deg (planned %.1f)\n", a.x(), b.x(), e.x(),
                std::remainder(b.y() - a.y(), 2 * kPi) * 180 / kPi, std::remainder(e.y() - a.y(), 2 * kPi) * 180 / kPi);
  }
  EXPECT_EQ(pushed.on_table, table_name_);
  EXPECT_LT(pushed.tilt, 10 * kPi / 180);
  EXPECT_GT(d1, d0 + 0.08);
  for (size_t i = 0; i < mid.objects.size(); ++i) {
    EXPECT_FALSE(mid.objects[i].on_floor) << mid.objects[i].name;
    if (static_cast<int>(i) == index) continue;
    EXPECT_LT((mid.objects[i].position - start.objects[i].position).norm(), 0.005)
        << mid.objects[i].name << " was disturbed";
  }

  // Now graspable from its side-on dock, and the pick holds it.
  const perception::ObjectEstimate now_estimate = Estimate(pushed);
  const Eigen::Vector3d grasp_dock = DockPose(table_, DockBearing(table_, now_estimate));
  Teleport(grasp_dock);
  Settle(5);
  const JointVector q0 = io_->Tick().arm.joints;
  const GraspPlan g = PlanGrasp(now_estimate, grasp_dock, table_, planner, q0);
  ASSERT_TRUE(g.ok) << g.reason;
  const MotionResult to_pre = planner.JointMove(q0, g.q_pre, WorldAt(grasp_dock));
  ASSERT_TRUE(to_pre.ok) << to_pre.error;
  ArmSequence pick(PickSteps(g, to_pre.trajectory));
  ASSERT_EQ(Run(&pick, 60.0), SequenceState::kDone) << pick.error();
  const double lifted = world_->Truth().objects[index].position.z() - pushed.position.z();
  std::printf("picked after the nudge: %s grasp at pitch %.0f deg, lifted %.1f mm\n", ToString(g.kind),
              g.grasp.pitch * 180 / kPi, lifted * 1e3);
  EXPECT_GT(lifted, 0.09);
  for (const sim::ObjectTruth& o : world_->Truth().objects) EXPECT_FALSE(o.on_floor) << o.name;
}

}  // namespace
}  // namespace youbot::autonomy::manipulation
