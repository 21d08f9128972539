#include "server/autonomy/missions/nudge_history.h"

#include <gtest/gtest.h>

namespace youbot::autonomy::missions {
namespace {

TEST(NudgeHistoryTest, ANudgeThatMissesCountsWhereTheObjectStayed) {
  // Planned to move the object 10 cm, it did not move: the object is still at (0, 0).
  NudgeHistory history;
  history.Record(NudgeKind::kCage, {0.0, 0.0}, Eigen::Vector2d(0.10, 0.0));
  EXPECT_EQ(history.CountNear({0.0, 0.0}, 0.06), 1);
  history.Record(NudgeKind::kCage, {0.0, 0.0}, Eigen::Vector2d(0.10, 0.0));
  EXPECT_EQ(history.CountNear({0.005, 0.0}, 0.06), 2);
}

TEST(NudgeHistoryTest, ANudgeThatWorksCountsWhereItLeftTheObject) {
  NudgeHistory history;
  history.Record(NudgeKind::kCage, {0.0, 0.0}, Eigen::Vector2d(0.10, 0.0));
  EXPECT_EQ(history.CountNear({0.11, 0.01}, 0.06), 1);
  EXPECT_EQ(history.CountNear({0.30, 0.0}, 0.06), 0);  // another object
}

TEST(NudgeHistoryTest, ANudgeWithoutAPlanCountsWhereItWasTried) {
  NudgeHistory history;
  history.Record(NudgeKind::kCage, {0.2, 0.1}, std::nullopt);
  EXPECT_EQ(history.CountNear({0.2, 0.1}, 0.06), 1);
  EXPECT_EQ(history.CountNear({0.0, 0.0}, 0.06), 0);
}

TEST(NudgeHistoryTest, ANudgeCountsOnceWhenItsPlanMovesTheObjectLittle) {
  NudgeHistory history;
  history.Record(NudgeKind::kCage, {0.0, 0.0}, Eigen::Vector2d(0.02, 0.0));
  EXPECT_EQ(history.CountNear({0.01, 0.0}, 0.06), 1);
}


TEST(NudgeHistoryTest, EachKindIsCountedOnItsOwnAndAllTogether) {
  // Two pushes that did not move the object, one sweep that did.
  NudgeHistory history;
  history.Record(NudgeKind::kPush, {0.0, 0.0}, Eigen::Vector2d(0.08, 0.0));
  history.Record(NudgeKind::kPush, {0.001, 0.0}, Eigen::Vector2d(0.08, 0.0));
  history.Record(NudgeKind::kClusterSweep, {0.0, 0.0}, Eigen::Vector2d(0.0, 0.12));
  EXPECT_EQ(history.CountNear({0.0, 0.0}, 0.06, NudgeKind::kPush), 2);
  EXPECT_EQ(history.CountNear({0.0, 0.0}, 0.06, NudgeKind::kClusterSweep), 1);
  EXPECT_EQ(history.CountNear({0.0, 0.0}, 0.06, NudgeKind::kCage), 0);
  EXPECT_EQ(history.CountNear({0.0, 0.0}, 0.06), 3);
  EXPECT_EQ(history.CountNear({0.0, 0.12}, 0.06, NudgeKind::kPush), 0);  // where the sweep left it
}


TEST(NudgeHistoryTest, FutilePushesAreTheOnesThatLeftTheObjectWhereItWas) {
  // Two pushes: the first moved the object 1 mm, the second 5 cm (both were planned to move it 8 cm).
  NudgeHistory history;
  history.Record(NudgeKind::kPush, {0.0, 0.0}, Eigen::Vector2d(0.08, 0.0));
  history.Record(NudgeKind::kPush, {0.001, 0.0}, Eigen::Vector2d(0.081, 0.0));
  EXPECT_EQ(history.CountFutile({0.002, 0.0}, 0.015, NudgeKind::kPush), 2);  // still there: both futile
  EXPECT_EQ(history.CountFutile({0.051, 0.0}, 0.015, NudgeKind::kPush), 0);  // moved on: none
  EXPECT_EQ(history.CountFutile({0.002, 0.0}, 0.015, NudgeKind::kClusterSweep), 0);
}

}  // namespace
}  // namespace youbot::autonomy::missions
