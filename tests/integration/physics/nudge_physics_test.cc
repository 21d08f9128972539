// Nudge through RobotIO in the default house: the easy table's object 5 cm from the centre
// is out of the arm's reach from every side-on dock. The base is teleported to the
// planner's front-on nudge dock (a test fixture may), object estimates come from the true
// poses (ground truth is fine here; perception has its own tests), and from then on only
// RobotIO is used: the nudge steps run through SimRobotIO. The truth must show the object
// moved into graspable range, standing, still on the table, nothing else disturbed; then,
// from the side-on grasp dock, the pick must succeed.
#include <cmath>
#include <cstdio>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include "server/autonomy/manipulation/arm_sequence.h"
#include "server/autonomy/manipulation/grasp_planner.h"
#include "server/autonomy/manipulation/nudge_planner.h"
#include "tests/integration/physics/nudge_test_fixture.h"

namespace youbot::autonomy::manipulation {
namespace {

class NudgePhysicsTest : public TableFixture {
 protected:
  void SetUp() override { LoadDefaultHouse(sim::TableKind::kEasy); }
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
  RunNudge(planner, plan);
  ASSERT_FALSE(HasFatalFailure());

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
  const perception::ObjectEstimate now_estimate = Estimate(pushed, table_.height);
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

// The same nudge when the base stops off the planned dock and the estimate is off: the
// plan is made from the believed poses (the dock and the estimate), the robot is elsewhere.
// Each case must still leave the object standing on the table, further out, nothing else
// disturbed; when it is still out of reach a second nudge is planned from a fresh estimate.
// The figures say how far out it got and whether it is graspable then. Re-planned from the
// pose reached, the object must end graspable.
TEST_F(NudgePhysicsTest, ToleratesDockingAndEstimateErrors) {
  struct Case {
    Eigen::Vector3d base_error;    // true base pose minus the believed one (x, y in the base frame, yaw)
    Eigen::Vector2d object_error;  // estimate minus the true centre (map frame)
    bool replan = false;           // re-plan with PlanNudge from the pose reached (known)
  };
  const Case cases[] = {{{0.01, 0.0, 0.0}, {0.0, 0.0}},   {{-0.01, 0.0, 0.0}, {0.0, 0.0}},
                        {{0.0, 0.01, 0.0}, {0.0, 0.0}},   {{0.0, -0.01, 0.0}, {0.0, 0.0}},
                        {{0.0, 0.0, 0.02}, {0.0, 0.0}},   {{0.0, 0.0, -0.02}, {0.0, 0.0}},
                        {{0.0, 0.0, 0.0}, {0.005, 0.005}}, {{0.0, 0.0, 0.0}, {-0.005, -0.005}},
                        {{0.0, -0.01, 0.0}, {0.0, 0.0}, true}, {{0.0, 0.0, -0.02}, {0.0, 0.0}, true}};
  const ArmKinematics k;
  const ArmMotionPlanner planner(k);
  int graspable = 0;
  for (const Case& c : cases) {
    LoadDefaultHouse(sim::TableKind::kEasy);
    Settle(20);
    std::vector<int> indices;
    std::vector<perception::ObjectEstimate> estimates = TableEstimates(&indices);
    size_t target = 0;
    for (size_t i = 0; i < estimates.size(); ++i) {
      if (FromCentre(estimates[i].center) < FromCentre(estimates[target].center)) target = i;
    }
    const int index = indices[target];
    const sim::GroundTruth start = world_->Truth();
    std::vector<perception::ObjectEstimate> others;
    for (size_t i = 0; i < estimates.size(); ++i) {
      if (i != target) others.push_back(estimates[i]);
    }
    perception::ObjectEstimate believed = estimates[target];
    double planned = 0.0, first = 0.0;
    believed.center.head<2>() += c.object_error;
    const JointVector home = io_->Tick().arm.joints;
    // Nudge; when the object is still out of reach, nudge it again from a fresh estimate
    // (as the behaviour does after re-scanning the table).
    int nudges = 0;
    for (; nudges < 2; ++nudges) {
      if (nudges > 0) {
        believed = Estimate(world_->Truth().objects[index], table_.height);
        believed.center.head<2>() += c.object_error;
        const Eigen::Vector3d dock = DockPose(table_, DockBearing(table_, believed));
        if (PlanGrasp(believed, dock, table_, planner, home).ok) break;
      }
      NudgePlan plan = ChooseNudge(believed, others, table_, planner, home);
      if (!plan.ok && nudges > 0) {
        std::printf("no second nudge: %s\n", plan.reason.c_str());
        break;
      }
      ASSERT_TRUE(plan.ok) << "nudge " << nudges + 1 << " with the base off by " << c.base_error.transpose()
                           << ", the estimate by " << c.object_error.transpose() << ", the object "
                           << FromCentre(world_->Truth().objects[index].position) << " m out: " << plan.reason;
      const Eigen::Vector3d actual = BaseToMap(plan.base_pose, {c.base_error.x(), c.base_error.y(), 0}) +
                                     Eigen::Vector3d(0, 0, plan.base_pose.z() + c.base_error.z());
      Teleport({actual.x(), actual.y(), actual.z()});
      Settle(5);
      if (c.replan) {
        NudgePlan again = PlanNudge(believed, others, table_, actual, planner, home);
        ASSERT_TRUE(again.ok) << "from the pose reached: " << again.reason;
        plan = std::move(again);
      }
      if (nudges == 0) planned = plan.expected_distance;
      RunNudge(planner, plan);
      ASSERT_FALSE(HasFatalFailure());
      if (nudges == 0) first = FromCentre(world_->Truth().objects[index].position);
    }
    const sim::GroundTruth end = world_->Truth();
    const sim::ObjectTruth& o = end.objects[index];
    const perception::ObjectEstimate now = Estimate(o, table_.height);
    const Eigen::Vector3d dock = DockPose(table_, DockBearing(table_, now));
    const bool can_grasp = PlanGrasp(now, dock, table_, planner, home).ok;
    graspable += can_grasp;
    // Re-planned from the pose reached (the behaviour knows where it stopped): as good as a
    // perfect dock.
    if (c.replan) {
      EXPECT_TRUE(can_grasp);
    }
    std::printf("base off by (%+.3f, %+.3f) m %+.2f rad%s, estimate off by (%+.3f, %+.3f) m: %.3f -> %.3f m from the "
                "centre (planned %.3f; %.3f after the first nudge, %d nudges), tilt %.2f deg, %s\n",
                c.base_error.x(), c.base_error.y(), c.base_error.z(), c.replan ? " (re-planned there)" : "",
                c.object_error.x(), c.object_error.y(),
                FromCentre(start.objects[index].position), FromCentre(o.position), planned, first, nudges,
                o.tilt * 180 / kPi, can_grasp ? "graspable" : "NOT graspable");
    EXPECT_EQ(o.on_table, table_name_);
    EXPECT_LT(o.tilt, 10 * kPi / 180);
    EXPECT_GT(FromCentre(o.position), FromCentre(start.objects[index].position) + 0.05);
    for (size_t i = 0; i < end.objects.size(); ++i) {
      EXPECT_FALSE(end.objects[i].on_floor) << end.objects[i].name;
      if (static_cast<int>(i) != index) {
        EXPECT_LT((end.objects[i].position - start.objects[i].position).norm(), 0.005) << end.objects[i].name;
      }
    }
  }
  std::printf("graspable after at most two nudges in %d of %zu perturbed runs\n", graspable, std::size(cases));
}

}  // namespace
}  // namespace youbot::autonomy::manipulation
