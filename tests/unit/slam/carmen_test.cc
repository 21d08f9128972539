#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <sstream>

#include "server/autonomy/slam/carmen_log.h"
#include "server/autonomy/slam/relation_metrics.h"

namespace youbot::autonomy::slam {
namespace {

TEST(CarmenLog, TimestampsAreExactMicroseconds) {
  EXPECT_EQ(ParseTimestampMicros("976052905.167303"), 976052905167303);
  EXPECT_EQ(ParseTimestampMicros("85.2896"), 85289600);
  EXPECT_EQ(ParseTimestampMicros("12"), 12000000);
  EXPECT_FALSE(ParseTimestampMicros("1.2345678"));
  EXPECT_FALSE(ParseTimestampMicros("abc"));
}

TEST(CarmenLog, ParsesFlaserAndOdomAndSkipsTheRest) {
  std::istringstream in(
      "# message_name [message contents] ipc_timestamp ipc_hostname logger_timestamp\n"
      "PARAM robot_frontlaser_offset 0.0 nohost 0\n"
      "ODOM 0.100000 -0.200000 0.300000 0.5 0.1 0.0 976052857.337284 nohost 0.000000\n"
      "FLASER 3 1.07 2.50 81.83 0.1 -0.2 0.3 1.1 1.2 -0.5 976052857.337530 nohost 0.000246\n"
      "FLASER 2 1.0 notanumber 0 0 0 0 0 0 1.0 nohost 0\n"
      "FLASER 2 1.0 2.0 0 0 0 0 0 0 976052858.5 nohost 0.3\n");
  const CarmenLog log = ParseCarmenLog(in);
  ASSERT_EQ(log.scans.size(), 2u);
  ASSERT_EQ(log.odometry.size(), 1u);
  EXPECT_EQ(log.malformed_lines, 1);
  const CarmenLaserScan& s = log.scans[0];
  ASSERT_EQ(s.ranges.size(), 3u);
  EXPECT_FLOAT_EQ(s.ranges[1], 2.5f);
  EXPECT_DOUBLE_EQ(s.laser_pose.x(), 0.1);
  EXPECT_DOUBLE_EQ(s.odometry.y(), 1.2);
  EXPECT_DOUBLE_EQ(s.odometry.rotation(), -0.5);
  EXPECT_EQ(s.timestamp_us, 976052857337530);
  EXPECT_EQ(log.scans[1].timestamp_us, 976052858500000);
  EXPECT_DOUBLE_EQ(log.odometry[0].pose.rotation(), 0.3);
  EXPECT_DOUBLE_EQ(log.odometry[0].translational_velocity, 0.5);

  const LidarScan scan = ToLidarScan(s, 49.0);
  EXPECT_DOUBLE_EQ(scan.angle_min, -std::numbers::pi / 2);
  EXPECT_DOUBLE_EQ(scan.angle_increment, std::numbers::pi / 3);
  EXPECT_GE(scan.ranges[2], scan.range_max);  // 81.83: no hit
}

TEST(CarmenLog, StopsAfterMaxScans) {
  std::istringstream in(
      "FLASER 1 1.0 0 0 0 0 0 0 1.0 h 0\nFLASER 1 1.0 0 0 0 0 0 0 2.0 h 0\nFLASER 1 1.0 0 0 0 0 0 0 3.0 h 0\n");
  EXPECT_EQ(ParseCarmenLog(in, 2).scans.size(), 2u);
}

TEST(Relations, ParsesLines) {
  std::istringstream in(
      "976052905.167303 976052911.885496 -0.056990 -0.128430 0.000000 0.000000 0.000000 -1.682210\n"
      "\n"
      "1.0 2.0 1 2\n");
  int malformed = 0;
  const auto relations = ParseRelations(in, &malformed);
  ASSERT_EQ(relations.size(), 1u);
  EXPECT_EQ(malformed, 1);
  EXPECT_EQ(relations[0].t1_us, 976052905167303);
  EXPECT_EQ(relations[0].t2_us, 976052911885496);
  EXPECT_DOUBLE_EQ(relations[0].relative.x(), -0.05699);
  EXPECT_DOUBLE_EQ(relations[0].relative.rotation(), -1.68221);
}

TEST(Relations, MetricOnAHandMadeTrajectory) {
  // Truth: 1 m forward, then a 90 deg left turn with 1 m forward.
  TimedTrajectory trajectory;
  trajectory[1000000] = Rigid2d(5.0, 5.0, std::numbers::pi / 2);  // start anywhere: the metric is relative
  trajectory[2000000] = Rigid2d(5.0, 6.1, std::numbers::pi / 2);  // 0.1 m too far
  trajectory[3000000] = Rigid2d(4.0, 6.1, std::numbers::pi + 0.02);  // heading 0.02 rad off
  std::vector<Relation> relations = {
      {1000000, 2000000, Rigid2d(1.0, 0.0, 0.0)},
      {2000000, 3000000, Rigid2d(0.0, 1.0, std::numbers::pi / 2)},
      {1000000, 9000000, Rigid2d(1.0, 0.0, 0.0)},  // not in the trajectory: skipped
  };
  const RelationMetrics m = EvaluateRelations(trajectory, relations);
  EXPECT_EQ(m.num_relations, 3);
  EXPECT_EQ(m.num_evaluated, 2);
  // Relation 1: estimated (1.1, 0, 0) vs (1, 0, 0): 0.1 m, 0 deg.
  // Relation 2: estimated = x2^-1 x3 = (0, 1, pi/2 + 0.02): error E = (R(-pi/2)(0,0), 0.02): 0 m, 0.02 rad.
  EXPECT_NEAR(m.translation_mean, 0.05, 1e-9);
  EXPECT_NEAR(m.translation_std, 0.05, 1e-9);
  EXPECT_NEAR(m.translation_max, 0.1, 1e-9);
  EXPECT_NEAR(m.rotation_mean_deg, 0.5 * RadToDeg(0.02), 1e-9);
  EXPECT_NEAR(m.rotation_max_deg, RadToDeg(0.02), 1e-9);
}

}  // namespace
}  // namespace youbot::autonomy::slam
