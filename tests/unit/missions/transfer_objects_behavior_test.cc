// TransferObjectsBehavior on synthetic frames: requests that cannot run fail at once with a
// reason, and Cancel() makes the arm safe before the behaviour reports kCanceled.
#include "server/autonomy/missions/transfer_objects_behavior.h"

#include <gtest/gtest.h>

namespace youbot::autonomy::missions {
namespace {

std::vector<TableReport> Tables() {
  TableReport a;
  a.id = "table-1";
  a.center = {2.0, 0.0};
  a.radius = 0.4;
  a.height = 0.185;
  a.kind = TableKind::kEasy;
  TableReport b = a;
  b.id = "table-2";
  b.center = {-2.0, 0.0};
  b.kind = TableKind::kEmpty;
  return {a, b};
}

TEST(TransferObjectsBehaviorTest, FailsAtOnceWithoutTables) {
  TransferObjectsBehavior b({}, {}, {"table-1", "table-2"}, 0.0);
  EXPECT_EQ(b.status().state, BehaviorState::kFailed);
  EXPECT_NE(b.status().error.find("IdentifyTables"), std::string::npos) << b.status().error;
}

TEST(TransferObjectsBehaviorTest, FailsOnAnUnknownOrRepeatedId) {
  TransferObjectsBehavior unknown({}, Tables(), {"table-1", "table-9"}, 0.0);
  EXPECT_EQ(unknown.status().state, BehaviorState::kFailed);
  EXPECT_NE(unknown.status().error.find("table-9"), std::string::npos);
  EXPECT_NE(unknown.status().error.find("table-1, table-2"), std::string::npos) << unknown.status().error;
  TransferObjectsBehavior same({}, Tables(), {"table-1", "table-1"}, 0.0);
  EXPECT_EQ(same.status().state, BehaviorState::kFailed);
}

TEST(TransferObjectsBehaviorTest, CancelWithTheArmHomeEndsAtOnce) {
  TransferObjectsBehavior b({}, Tables(), {"table-1", "table-2"}, 0.0);
  ASSERT_EQ(b.status().state, BehaviorState::kRunning);
  mapping::Mapper mapper;
  SensorFrame s;
  TransferTickInput input;
  input.sensors = &s;
  b.Cancel();
  const CommandFrame c = b.Tick(input, mapper);
  EXPECT_EQ(b.status().state, BehaviorState::kCanceled);
  EXPECT_EQ(c.base.forward, 0.0);
  EXPECT_EQ(c.base.lateral, 0.0);
  EXPECT_EQ(c.base.yaw_rate, 0.0);
}

TEST(TransferObjectsBehaviorTest, CancelWithTheArmOutHomesItFirst) {
  TransferObjectsBehavior b({}, Tables(), {"table-1", "table-2"}, 0.0);
  mapping::Mapper mapper;
  SensorFrame s;
  s.arm.joints = {0.3, 0.4, 0.5, 0.3, 0.0};
  TransferTickInput input;
  input.sensors = &s;
  b.Cancel();
  bool opened = false;
  int ticks = 0;
  // The arm follows its targets at once (an ideal servo).
  for (; ticks < 400 && b.status().state == BehaviorState::kRunning; ++ticks) {
    s.time = input.time = 0.05 * ticks;
    const CommandFrame c = b.Tick(input, mapper);
    EXPECT_EQ(c.base.forward, 0.0);
    EXPECT_EQ(c.base.yaw_rate, 0.0);
    if (b.status().state == BehaviorState::kRunning) {
      EXPECT_EQ(b.status().phase, "stowing (canceling)");
    }
    if (c.gripper_closed && !*c.gripper_closed) opened = true;
    if (c.arm_targets) s.arm.joints = *c.arm_targets;
  }
  EXPECT_EQ(b.status().state, BehaviorState::kCanceled);
  EXPECT_TRUE(opened);
  EXPECT_GT(ticks, 5);
  for (double q : s.arm.joints) EXPECT_NEAR(q, 0.0, 1e-6);
}

}  // namespace
}  // namespace youbot::autonomy::missions
