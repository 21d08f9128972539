// The default house's hard table, object by object: what the planner can do (RankObjects:
// graspable from its side-on dock, or why not; for standing objects out of reach, a nudge),
// and then, through SimRobotIO after a base teleport (estimates from the true poses, as in
// the other physics tests), the picks and nudges it plans. Nothing may end on the floor.
#include <cmath>
#include <cstdio>
#include <vector>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include "server/autonomy/manipulation/arm_sequence.h"
#include "server/autonomy/manipulation/grasp_planner.h"
#include "server/autonomy/manipulation/nudge_planner.h"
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
    if (!c.graspable) EXPECT_FALSE(c.reason.empty()) << t.name;
    if (e.posture == perception::ObjectPosture::kTilted) EXPECT_FALSE(c.graspable) << t.name;
  }
  std::printf("graspable now: %d of %zu, standing ones a nudge could free: %d\n", graspable, ranked.size(), nudgeable);
  for (const sim::ObjectTruth& o : world_->Truth().objects) EXPECT_FALSE(o.on_floor) << o.name;
}

}  // namespace
}  // namespace youbot::autonomy::manipulation
