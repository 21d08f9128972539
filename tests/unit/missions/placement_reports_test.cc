#include "server/autonomy/missions/placement_reports.h"

#include <gtest/gtest.h>

namespace youbot::autonomy::missions {
namespace {

ObjectTransferReport SetDownStanding(double x, double y) {
  ObjectTransferReport r;
  r.moved = true;
  r.standing = true;
  r.spot = Eigen::Vector3d(x, y, 0.185);
  return r;
}

perception::ObjectEstimate Seen(double x, double y, perception::ObjectPosture posture, int points) {
  perception::ObjectEstimate e;
  e.center = {x, y, 0.21};
  e.posture = posture;
  e.height = posture == perception::ObjectPosture::kStanding ? 0.1 : 0.05;
  e.points = points;
  return e;
}

TEST(PlacementReportsTest, AnObjectSeenFallenOverAtItsSpotIsNoLongerStanding) {
  // Three set down standing: the first is seen lying 2 cm from its spot (knocked over),
  // the second still standing, the third not seen (outside this scan's view).
  std::vector<ObjectTransferReport> reports = {SetDownStanding(0.0, 0.0), SetDownStanding(0.3, 0.0),
                                               SetDownStanding(0.0, 0.3)};
  const std::vector<perception::ObjectEstimate> scan = {
      Seen(0.02, 0.0, perception::ObjectPosture::kLying, 200),
      Seen(0.025, 0.01, perception::ObjectPosture::kStanding, 12),  // a sliver peeled off it
      Seen(0.301, 0.002, perception::ObjectPosture::kStanding, 180)};
  const auto not_covered = [](const Eigen::Vector2d&) { return false; };
  EXPECT_EQ(MarkFallenOver(scan, 0.04, {}, not_covered, &reports), 1);
  EXPECT_FALSE(reports[0].standing);
  EXPECT_TRUE(reports[0].moved);
  EXPECT_NE(reports[0].reason.find("fallen over"), std::string::npos);
  EXPECT_TRUE(reports[1].standing);
  EXPECT_TRUE(reports[2].standing);
  EXPECT_EQ(MarkFallenOver(scan, 0.04, {}, not_covered, &reports), 0);  // once
}

TEST(PlacementReportsTest, ReportsNotSetDownStandingAreLeftAsTheyAre) {
  ObjectTransferReport lying = SetDownStanding(0.0, 0.0);
  lying.standing = false;
  lying.reason = "set down lying";
  ObjectTransferReport failed;
  failed.reason = "out of reach";
  std::vector<ObjectTransferReport> reports = {lying, failed};
  const std::vector<perception::ObjectEstimate> scan = {Seen(0.0, 0.0, perception::ObjectPosture::kLying, 200)};
  EXPECT_EQ(MarkFallenOver(scan, 0.04, {}, [](const Eigen::Vector2d&) { return true; }, &reports), 0);
  EXPECT_EQ(reports[0].reason, "set down lying");
  EXPECT_EQ(reports[1].reason, "out of reach");
}


TEST(PlacementReportsTest, AnObjectGoneFromASpotTheScanSeesIsNoLongerStanding) {
  // Set down standing at two spots; the scan sees no object at either, but it sees the table
  // top all round the first only (the second lies outside its view).
  std::vector<ObjectTransferReport> reports = {SetDownStanding(0.0, 0.0), SetDownStanding(0.3, 0.0)};
  const std::vector<perception::ObjectEstimate> scan = {
      Seen(0.08, 0.0, perception::ObjectPosture::kLying, 200)};  // where the first one fell
  const auto top_seen = [](const Eigen::Vector2d& spot) { return spot.norm() < 0.1; };
  EXPECT_EQ(MarkFallenOver(scan, 0.04, {}, top_seen, &reports), 1);
  EXPECT_FALSE(reports[0].standing);
  EXPECT_NE(reports[0].reason.find("spot empty"), std::string::npos);
  EXPECT_TRUE(reports[1].standing);
}

}  // namespace
}  // namespace youbot::autonomy::missions
