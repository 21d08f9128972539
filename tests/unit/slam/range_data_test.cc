#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "server/autonomy/slam/range_data.h"

namespace youbot::autonomy::slam {
namespace {

TEST(ScanToRangeData, NoHitBeamsBecomeClippedFreeRaysThroughTheMount) {
  LidarScan scan;
  scan.angle_min = -std::numbers::pi / 2;
  scan.angle_increment = std::numbers::pi / 2;
  scan.range_max = 5.0;
  scan.ranges = {2.0f, 5.0f, 7.0f, std::numeric_limits<float>::quiet_NaN(), 0.01f};
  scan.mount = Eigen::Vector3d(0.2, 0.0, std::numbers::pi / 2);  // laser looks left
  RangeDataOptions options;
  options.missing_data_ray_length = 3.0;
  const RangeData data = ScanToRangeData(scan, options);
  EXPECT_NEAR(data.origin.x(), 0.2, 1e-6);
  ASSERT_EQ(data.returns.size(), 1u);
  // Beam 0 at -90 deg in the laser frame points along +x of the base (laser yawed +90).
  EXPECT_NEAR(data.returns[0].x(), 2.2, 1e-5);
  EXPECT_NEAR(data.returns[0].y(), 0.0, 1e-5);
  ASSERT_EQ(data.misses.size(), 2u);  // 5.0 (>= range_max) and 7.0
  EXPECT_NEAR(data.misses[0].x(), 0.2, 1e-5);
  EXPECT_NEAR(data.misses[0].y(), 3.0, 1e-5);  // clipped to the missing-data length

  options.max_range = 1.5;  // clip: the 2 m return becomes a no-hit of at most 1.5 m
  const RangeData clipped = ScanToRangeData(scan, options);
  EXPECT_TRUE(clipped.returns.empty());
  ASSERT_EQ(clipped.misses.size(), 3u);
  EXPECT_NEAR(clipped.misses[0].x(), 1.7, 1e-5);
}

TEST(VoxelFilter, OnePointPerVoxelAndAdaptiveKeepsEnough) {
  PointCloud points;
  for (int i = 0; i < 1000; ++i) points.emplace_back(0.001f * i, 0.0f);  // 1 m line, 1 mm apart
  EXPECT_EQ(VoxelFilter(points, 0.1).size(), 10u);
  AdaptiveVoxelFilterOptions options;
  options.max_length = 0.5;
  options.min_num_points = 100;
  const PointCloud adaptive = AdaptiveVoxelFilter(points, options);
  EXPECT_GE(adaptive.size(), 100u);
  EXPECT_LT(adaptive.size(), 400u);
}

}  // namespace
}  // namespace youbot::autonomy::slam
