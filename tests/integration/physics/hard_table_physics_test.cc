// The default house's hard table, object by object: what the planner can do (RankObjects:
// graspable from its side-on dock, or why not; for standing objects out of reach, a nudge),
// and then, through SimRobotIO after base teleports (estimates from the true poses, as in
// the other physics tests), the cluster broken up: pushes (ChoosePush) and picks from
// side-on or front-on docks, each object set down apart on the same table. Nothing may end
// on the floor.
#include <algorithm>
#include <cmath>
#include <optional>
#include <cstdio>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include "server/autonomy/manipulation/arm_sequence.h"
#include "server/autonomy/manipulation/grasp_planner.h"
#include "server/autonomy/manipulation/nudge_planner.h"
#include "sim/scenario/generator.h"
#include "tests/integration/physics/nudge_test_fixture.h"

namespace youbot::autonomy::manipulation {
namespace {

class HardTablePhysicsTest : public TableFixture {
 protected:
  void SetUp() override { LoadDefaultHouse(sim::TableKind::kHard); }
};

TEST_F(HardTablePhysicsTest, ReportsPerObjectAndRunsWhatIsPlanned) {
  const ArmKinematics k;
  const ArmMotionPlanner planner(k);
  Settle(20);
  std::vector<int> indices;
  const std::vector<perception::ObjectEstimate> estimates = TableEstimates(&indices);
  ASSERT_EQ(estimates.size(), 5u);
  const JointVector home = io_->Tick().arm.joints;
  const std::vector<ObjectChoice> ranked = RankObjects(estimates, table_, planner, home);
  ASSERT_EQ(ranked.size(), estimates.size());
  const sim::GroundTruth start = world_->Truth();
  int graspable = 0, nudgeable = 0;
  for (const ObjectChoice& c : ranked) {
    const perception::ObjectEstimate& e = estimates[c.index];
    const sim::ObjectTruth& t = start.objects[indices[c.index]];
    std::string nudge = "-";
    if (!c.graspable && e.posture == perception::ObjectPosture::kStanding) {
      std::vector<perception::ObjectEstimate> others;
      for (size_t j = 0; j < estimates.size(); ++j) {
        if (static_cast<int>(j) != c.index) others.push_back(estimates[j]);
      }
      const NudgePlan n = ChooseNudge(e, others, table_, planner, home);
      nudge = n.ok ? "nudge planned" : n.reason;
      nudgeable += n.ok;
    }
    std::printf("%-26s %-8s %-9s %.3f m from the centre, %.0f mm free: %s%s | %s\n", t.name.c_str(),
                perception::ToString(e.shape), perception::ToString(e.posture), FromCentre(e.center),
                c.clearance * 1e3, c.graspable ? "graspable" : "not graspable: ", c.reason.c_str(), nudge.c_str());
    graspable += c.graspable;
    // Every refusal says why; tilted objects are never given a grasp.
    if (!c.graspable) {
      EXPECT_FALSE(c.reason.empty()) << t.name;
    }
    if (e.posture == perception::ObjectPosture::kTilted) {
      EXPECT_FALSE(c.graspable) << t.name;
    }
    // The cluster is packed: the clearances come from the footprints (a lying object's runs
    // along its axis; the fixture once left them empty and gave the pink box 36 mm).
    EXPECT_LT(c.clearance, 0.015) << t.name;
  }
  std::printf("graspable now: %d of %zu, standing ones a nudge could free: %d\n", graspable, ranked.size(), nudgeable);
  for (const sim::ObjectTruth& o : world_->Truth().objects) EXPECT_FALSE(o.on_floor) << o.name;
}


// Breaking the cluster up, through SimRobotIO: after each action the table is estimated
// again (true poses); the most free object that a side-on or a front-on dock can grasp is
// picked and set down apart on the same table's outer ring (standing ones standing, lying
// ones as they lay); when none can, the most free one a push frees is pushed (ChoosePush,
// most free first). Bounded rounds.
TEST_F(HardTablePhysicsTest, PicksTheFreeObjectsAndSetsThemApart) {
  const ArmKinematics k;
  const ArmMotionPlanner planner(k);
  Settle(20);
  const sim::GroundTruth start = world_->Truth();
  std::vector<int> moved;  // truth indices set down apart
  int nudges = 0, failed_picks = 0;
  for (int round = 0; round < 12; ++round) {
    std::vector<int> all_indices;
    const std::vector<perception::ObjectEstimate> all = TableEstimates(&all_indices);
    std::vector<perception::ObjectEstimate> estimates;
    std::vector<int> indices;
    for (size_t i = 0; i < all.size(); ++i) {
      if (std::find(moved.begin(), moved.end(), all_indices[i]) != moved.end()) continue;
      estimates.push_back(all[i]);
      indices.push_back(all_indices[i]);
    }
    if (estimates.empty()) break;
    const JointVector home = io_->Tick().arm.joints;
    const auto others_of = [&](size_t i) {
      std::vector<perception::ObjectEstimate> o;
      for (size_t j = 0; j < all.size(); ++j) {
        if (all_indices[j] != indices[i]) o.push_back(all[j]);
      }
      return o;
    };
    // The most free graspable one, side-on dock first, else front-on.
    const std::vector<ObjectChoice> ranked = RankObjects(estimates, table_, planner, home);
    int pick = -1;
    Eigen::Vector3d base = Eigen::Vector3d::Zero();
    GraspPlan g;
    for (const ObjectChoice& c : ranked) {
      if (c.clearance < 0.03) continue;
      if (c.graspable) {
        pick = c.index, base = c.dock, g = c.plan;
        break;
      }
      const FrontGrasp f = ChooseFrontGrasp(estimates[c.index], others_of(c.index), table_, planner, home);
      std::printf("  %s: %s\n", start.objects[indices[c.index]].name.c_str(),
                  f.ok ? "front-on grasp" : f.reason.c_str());
      if (f.ok) {
        pick = c.index, base = f.base_pose, g = f.plan;
        break;
      }
    }
    if (pick < 0) {
      // Nothing graspable: push the most free one out of the cluster.
      bool pushed = false;
      for (const ObjectChoice& c : ranked) {
        const NudgePlan n = ChoosePush(estimates[c.index], others_of(c.index), table_, planner, home);
        const int index = indices[c.index];
        std::printf("round %d: %s push: %s\n", round, start.objects[index].name.c_str(),
                    n.ok ? "planned" : n.reason.c_str());
        if (!n.ok) continue;
        const Eigen::Vector3d before = world_->Truth().objects[index].position;
        Teleport(n.base_pose);
        RunNudge(planner, n);
        const sim::ObjectTruth after = world_->Truth().objects[index];
        std::printf("round %d: pushed %.3f -> %.3f m from the centre (planned %.3f), %.1f mm from the prediction, "
                    "tilt %.1f deg, sweep %.1f deg\n",
                    round, FromCentre(before), FromCentre(after.position), n.expected_distance,
                    (after.position.head<2>() - n.expected.center.head<2>()).norm() * 1e3, after.tilt * 180 / kPi,
                    n.sweep * 180 / kPi);
        ++nudges;
        pushed = true;
        break;
      }
      if (!pushed) break;
      continue;
    }
    const int index = indices[pick];
    const sim::ObjectTruth before = world_->Truth().objects[index];
    Teleport(base);
    ArmWorld w = WorldAt(base);
    const std::vector<perception::ObjectEstimate> others = others_of(pick);
    AddObjectBoxes(others, table_, base, 0.025, 0.01, &w);
    const MotionResult to_pre = planner.JointMove(io_->Tick().arm.joints, g.q_pre, w);
    ASSERT_TRUE(to_pre.ok) << to_pre.error;
    ArmSequence seq(PickSteps(g, to_pre.trajectory));
    const SequenceState picked = Run(&seq, 60.0);
    const double lifted = world_->Truth().objects[index].position.z() - before.position.z();
    std::printf("round %d: %s %s, picked: %s, lifted %.1f mm\n", round, before.name.c_str(),
                perception::ToString(estimates[pick].posture), picked == SequenceState::kDone ? "yes" : seq.error().c_str(),
                lifted * 1e3);
    if (picked != SequenceState::kDone) {
      // Open, straight up, and look again (the object may have moved).
      ++failed_picks;
      ArmStep open;
      open.kind = ArmStep::Kind::kGripper;
      open.name = "open";
      open.close = false;
      // Back out along the approach, then up.
      ArmStep back;
      back.kind = ArmStep::Kind::kTrajectory;
      back.name = "back out";
      back.trajectory = g.approach;
      std::reverse(back.trajectory.points.begin(), back.trajectory.points.end());
      const MotionResult up = planner.JointMove(g.q_pre, {g.q_pre[0], 0, 0, 0, 0}, WorldAt(base));
      ASSERT_TRUE(up.ok) << up.error;
      ArmStep rise;
      rise.kind = ArmStep::Kind::kTrajectory;
      rise.name = "up";
      rise.trajectory = up.trajectory;
      ArmSequence recover({open, back, rise});
      ASSERT_EQ(Run(&recover, 30.0), SequenceState::kDone) << recover.error();
      Settle(20);
      continue;
    }
    // Set it down apart: the free outer spot nearest the arm, clear of every object.
    std::vector<Eigen::Vector2d> avoid;
    for (const perception::ObjectEstimate& e : all) avoid.push_back(e.center.head<2>());
    const Eigen::Vector2d j1 = BaseToMap(base, {k.geometry().j1[0], 0, 0}).head<2>();
    const bool lying = estimates[pick].posture == perception::ObjectPosture::kLying;
    std::optional<PlacePlan> place;
    Eigen::Vector2d spot = Eigen::Vector2d::Zero();
    PlacementOptions po;
    po.spacing = 0.14;
    const JointVector now = io_->Tick().arm.joints;
    ArmWorld wp = WorldAt(base);
    AddObjectBoxes(all, table_, base, 0.025, 0.01, &wp);
    for (int attempt = 0; attempt < 24 && !place; ++attempt) {
      const auto s = ChoosePlacementSpot(table_, avoid, j1, po);
      if (!s) break;
      avoid.push_back(*s);
      if ((*s - table_.center).norm() < 0.2) continue;
      PlacePlan p = lying ? PlanPlaceAsGrasped(g, *s, base, table_, planner, now)
                          : PlanPlace(g, *s, base, table_, planner, now);
      if (!p.ok) continue;
      if (!planner.JointMove(now, p.q_above, WorldAt(base), g.held).ok) continue;
      place = p;
      spot = *s;
    }
    ASSERT_TRUE(place.has_value()) << before.name << ": no spot to set it down";
    const MotionResult to_above = planner.JointMove(now, place->q_above, WorldAt(base), g.held);
    const MotionResult away = planner.JointMove(place->q_retreat, {place->q_retreat[0], 0, 0, 0, 0}, WorldAt(base));
    ASSERT_TRUE(to_above.ok && away.ok);
    ArmSequence put(PlaceSteps(*place, to_above.trajectory, away.trajectory));
    ASSERT_EQ(Run(&put, 60.0), SequenceState::kDone) << before.name << ": " << put.error();
    Settle(20);
    const sim::ObjectTruth after = world_->Truth().objects[index];
    std::printf("round %d: %s set down %.1f mm from its spot (%.3f m from the centre), tilt %.1f deg\n", round,
                before.name.c_str(), (after.position.head<2>() - spot).norm() * 1e3, FromCentre(after.position),
                after.tilt * 180 / kPi);
    EXPECT_FALSE(after.on_floor) << before.name;
    moved.push_back(index);
    for (const sim::ObjectTruth& o : world_->Truth().objects) ASSERT_FALSE(o.on_floor) << o.name;
  }
  std::printf("picked and set apart: %zu of 5, pushes %d, failed picks %d, sim time %.1f s\n", moved.size(), nudges,
              failed_picks, world_->time());
  // Measured: the pink box pushed out and picked, then the cyan cylinder (rolling, so pushed
  // four times); the purple cylinder is out of reach, the white box boxed in, the red box tilted.
  EXPECT_GE(moved.size(), 2u);
  for (const sim::ObjectTruth& o : world_->Truth().objects) EXPECT_FALSE(o.on_floor) << o.name;
}


// Cluster sweeps on the hard tables of the default house and generated houses 1-10 (base
// teleports, estimates from the true poses): while nothing on the table is graspable
// (side-on RankObjects or front-on ChooseFrontGrasp), the best cluster sweep over front-on
// docks every 0.2 rad is run, up to four per table. Nothing may end on the floor; the
// figures say how many tables end with a graspable object and how far the predictions were off.
TEST_F(HardTablePhysicsTest, ClusterSweepsOpenThePackedTables) {
  const ArmKinematics k;
  const ArmMotionPlanner planner(k);
  std::vector<double> bearings;
  for (int i = 0; i < 32; ++i) bearings.push_back(-kPi + i * 2 * kPi / 32);
  int tables = 0, opened = 0, sweeps = 0, stalled = 0, on_floor = 0;
  for (int house = 0; house <= 10; ++house) {
    if (house == 0) {
      LoadDefaultHouse(sim::TableKind::kHard);
    } else {
      Load(sim::GenerateHouse(static_cast<uint32_t>(house)), sim::TableKind::kHard);
    }
    ASSERT_FALSE(HasFatalFailure());
    Settle(20);
    ++tables;
    int graspable = 0;
    for (int round = 0; round <= 4; ++round) {
      std::vector<int> indices;
      const std::vector<perception::ObjectEstimate> estimates = TableEstimates(&indices);
      const JointVector home = io_->Tick().arm.joints;
      graspable = 0;
      for (const ObjectChoice& c : RankObjects(estimates, table_, planner, home)) {
        std::vector<perception::ObjectEstimate> others;
        for (size_t j = 0; j < estimates.size(); ++j) {
          if (static_cast<int>(j) != c.index) others.push_back(estimates[j]);
        }
        graspable += c.graspable || ChooseFrontGrasp(estimates[c.index], others, table_, planner, home).ok;
      }
      if (graspable > 0 || round == 4) break;
      const NudgePlan plan = ChooseClusterSweep(estimates, table_, bearings, planner, home);
      if (!plan.ok) {
        std::printf("house %d round %d: %s\n", house, round, plan.reason.c_str());
        break;
      }
      const sim::GroundTruth before = world_->Truth();
      Teleport(plan.base_pose);
      Settle(5);
      // As the behaviour does: the steps, and whatever happened the arm straight up after.
      const MotionResult to_above = planner.JointMove(io_->Tick().arm.joints, plan.q_above, WorldAt(plan.base_pose));
      ASSERT_TRUE(to_above.ok) << to_above.error;
      ArmSequence steps(NudgeSteps(plan, to_above.trajectory));
      if (Run(&steps, 60.0) != SequenceState::kDone) {
        std::printf("house %d round %d: the sweep stopped: %s\n", house, round, steps.error().c_str());
        ++stalled;
      }
      const JointVector q = io_->Tick().arm.joints;
      const MotionResult up = planner.CartesianMove(q, [&] {
        GripperPose p = k.Forward(q);
        p.position.z() += 0.08;
        return p;
      }(), WorldAt(plan.base_pose));
      ArmStep rise;
      rise.kind = ArmStep::Kind::kTrajectory;
      rise.name = "up";
      rise.trajectory = up.ok ? up.trajectory : JointTrajectory{};
      if (up.ok) {
        ArmSequence raise({rise});
        Run(&raise, 20.0);
      }
      Settle(20);
      ++sweeps;
      const sim::GroundTruth after = world_->Truth();
      std::string moved;
      for (size_t i = 0; i < indices.size(); ++i) {
        const sim::ObjectTruth& a = after.objects[indices[i]];
        const double d = (a.position - before.objects[indices[i]].position).head<2>().norm();
        if (d < 0.005) continue;
        char line[160];
        std::snprintf(line, sizeof line, " %s %.3f->%.3f m%s%s", a.name.c_str(),
                      FromCentre(before.objects[indices[i]].position), FromCentre(a.position),
                      a.tilt > 0.17 && before.objects[indices[i]].tilt < 0.17 ? " (tipped)" : "",
                      a.on_floor ? " ON THE FLOOR" : "");
        moved += line;
      }
      std::printf("house %d round %d: sweep %.1f deg, %zu carried (predicted), expected %.3f m out;%s\n", house, round,
                  plan.sweep * 180 / kPi, plan.carried.size(), plan.expected_distance, moved.c_str());
      for (const sim::ObjectTruth& o : after.objects) {
        EXPECT_FALSE(o.on_floor) << "house " << house << " " << o.name;
        on_floor += o.on_floor;
      }
    }
    opened += graspable > 0;
    std::printf("house %d: %d graspable after the sweeps\n", house, graspable);
  }
  std::printf("tables with a graspable object: %d of %d after %d sweeps (%d stopped short); on the floor %d\n", opened,
              tables, sweeps, stalled, on_floor);
  // Measured: 8 of 11 after 24 sweeps (9 after 21 before the lying grip; before any sweep:
  // none, the cluster sits where no dock reaches).
  EXPECT_GE(opened, 8);
}

}  // namespace
}  // namespace youbot::autonomy::manipulation
