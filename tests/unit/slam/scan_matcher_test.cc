#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "server/autonomy/slam/constraint_builder_2d.h"
#include "server/autonomy/slam/fast_correlative_scan_matcher_2d.h"
#include "server/autonomy/slam/gauss_newton_scan_matcher_2d.h"
#include "server/autonomy/slam/real_time_correlative_scan_matcher_2d.h"
#include "tests/unit/slam/synthetic_world.h"

namespace youbot::autonomy::slam {
namespace {

using testing::SyntheticWorld;

class ScanMatcherTest : public ::testing::Test {
 protected:
  ScanMatcherTest()
      : world_(SyntheticWorld::Default()),
        // A submap-like grid: scans from poses around (but not at) the test pose.
        grid_(world_.BuildGrid({Rigid2d(4.6, 2.6, 0.2), Rigid2d(5.5, 3.4, 1.2), Rigid2d(5.2, 2.5, -0.9),
                                Rigid2d(4.7, 3.5, 2.6), Rigid2d(5.8, 2.8, -2.6), Rigid2d(6.5, 3.6, 3.0)})),
        truth_(5.0, 3.0, 0.7) {
    const RangeData data = ScanToRangeData(world_.Scan(truth_), RangeDataOptions{});
    points_ = data.returns;
  }

  SyntheticWorld world_;
  ProbabilityGrid grid_;
  Rigid2d truth_;
  PointCloud points_;
};

TEST_F(ScanMatcherTest, RealTimeCorrelativeRecoversAKnownOffset) {
  RealTimeCorrelativeScanMatcherOptions options;
  options.linear_search_window = 0.3;
  options.angular_search_window = 0.35;
  const RealTimeCorrelativeScanMatcher2D matcher(options);
  const Rigid2d initial(truth_.x() + 0.12, truth_.y() - 0.08, truth_.rotation() + 0.06);
  Rigid2d found;
  const double score = matcher.Match(initial, points_, grid_, &found);
  EXPECT_GT(score, 0.6);
  EXPECT_NEAR(found.x(), truth_.x(), 0.05);
  EXPECT_NEAR(found.y(), truth_.y(), 0.05);
  EXPECT_NEAR(found.rotation(), truth_.rotation(), 0.02);
}

// A loop-closure match must pin the translation in both directions: the whole room scan
// does; the same scan's returns from the two long walls y = 0 and y = 10 alone (a
// corridor) do not: along x they can slide (aces clipped to 5 m had a closure 3.5 m off).
TEST_F(ScanMatcherTest, TranslationInformationRatioFlagsACorridor) {
  const double room = ConstraintBuilder2D::TranslationInformationRatio(grid_, points_, truth_);
  PointCloud corridor;
  for (const Eigen::Vector2f& p : points_) {
    const Eigen::Vector2d world = truth_ * Eigen::Vector2d(p.cast<double>());
    if ((std::abs(world.y()) < 0.1 || std::abs(world.y() - 10.0) < 0.1) && world.x() > 0.2 && world.x() < 11.8) {
      corridor.push_back(p);
    }
  }
  ASSERT_GT(corridor.size(), 20u);
  const double walls = ConstraintBuilder2D::TranslationInformationRatio(grid_, corridor, truth_);
  std::printf("translation information ratio: room %.3f, two parallel walls %.3f (%zu points)\n", room, walls,
              corridor.size());
  EXPECT_GT(room, 0.25);
  EXPECT_LT(walls, 0.05);
}

TEST_F(ScanMatcherTest, GaussNewtonRefinesToSubCellAccuracy) {
  GaussNewtonScanMatcherOptions options;
  options.translation_weight = 1.0;
  options.rotation_weight = 1.0;
  const GaussNewtonScanMatcher2D matcher(options);
  const Rigid2d initial(truth_.x() + 0.04, truth_.y() - 0.03, truth_.rotation() - 0.02);
  Rigid2d found;
  ScanMatchSummary summary;
  matcher.Match(initial.translation(), initial, points_, grid_, &found, &summary);
  EXPECT_LT(summary.final_cost, summary.initial_cost);
  EXPECT_NEAR(found.x(), truth_.x(), 0.01);
  EXPECT_NEAR(found.y(), truth_.y(), 0.01);
  EXPECT_NEAR(found.rotation(), truth_.rotation(), 0.005);
}

// A grid cell stands for every wall position inside it, so the map, and the match,
// can be off by up to half a cell depending on where the walls fall in their cells;
// the refinement itself adds no error beyond that.
TEST_F(ScanMatcherTest, GaussNewtonErrorStaysWithinHalfACellForAnyGridPhase) {
  GaussNewtonScanMatcherOptions options;
  options.translation_weight = 0.0;
  options.rotation_weight = 0.0;
  options.max_iterations = 100;
  const GaussNewtonScanMatcher2D matcher(options);
  const std::vector<Rigid2d> views = {Rigid2d(4.6, 2.6, 0.2), Rigid2d(5.5, 3.4, 1.2), Rigid2d(5.2, 2.5, -0.9),
                                      Rigid2d(4.7, 3.5, 2.6), Rigid2d(5.8, 2.8, -2.6), Rigid2d(6.5, 3.6, 3.0)};
  double worst = 0.0;
  for (const double phase : {0.0, 0.0125, 0.025, 0.0375}) {
    // phase 0: walls on cell boundaries; 0.025: walls through cell centres.
    const ProbabilityGrid grid = world_.BuildGrid(views, 0.05, Eigen::Vector2d(-1.0 - phase, -1.0 - phase));
    Rigid2d found;
    matcher.Match(truth_.translation(), Rigid2d(truth_.x() + 0.03, truth_.y() - 0.03, truth_.rotation()), points_,
                  grid, &found);
    const double error = (found.translation() - truth_.translation()).norm();
    worst = std::max(worst, error);
    EXPECT_LT(std::abs(found.x() - truth_.x()), 0.025 + 0.003) << "phase " << phase;
    EXPECT_LT(std::abs(found.y() - truth_.y()), 0.025 + 0.003) << "phase " << phase;
    if (phase == 0.025) {
      EXPECT_LT(error, 0.005);
    }
  }
  EXPECT_GT(worst, 0.01);  // the boundary-aligned grid does shift the match
}

TEST_F(ScanMatcherTest, GaussNewtonStaysAtTheTruthWithDefaultRegularisation) {
  const GaussNewtonScanMatcher2D matcher;
  Rigid2d found;
  matcher.Match(truth_.translation(), truth_, points_, grid_, &found);
  EXPECT_NEAR(found.x(), truth_.x(), 0.01);
  EXPECT_NEAR(found.y(), truth_.y(), 0.01);
  EXPECT_NEAR(found.rotation(), truth_.rotation(), 0.005);
}

TEST_F(ScanMatcherTest, BranchAndBoundEqualsExhaustiveSearch) {
  FastCorrelativeScanMatcherOptions options;
  options.branch_and_bound_depth = 4;
  const FastCorrelativeScanMatcher2D matcher(grid_, options);
  const PointCloud sparse = VoxelFilter(points_, 0.3);
  for (const Rigid2d& offset : {Rigid2d(0.2, -0.15, 0.04), Rigid2d(-0.3, 0.25, -0.07), Rigid2d(0.0, 0.0, 0.0)}) {
    const Rigid2d initial(truth_.translation() + offset.translation(), truth_.rotation() + offset.rotation());
    const PointCloud rotated = TransformPointCloud(sparse, Rigid2d::Rotation(initial.rotation()));
    const SearchParameters parameters(0.5, 0.1, rotated, grid_.limits().resolution);
    float bb_score = 0.0f, brute_score = 0.0f;
    Rigid2d bb_pose, brute_pose;
    ASSERT_TRUE(matcher.MatchWithSearchParameters(parameters, initial, sparse, 0.3f, false, &bb_score, &bb_pose));
    ASSERT_TRUE(
        matcher.MatchWithSearchParameters(parameters, initial, sparse, 0.3f, true, &brute_score, &brute_pose));
    EXPECT_FLOAT_EQ(bb_score, brute_score);
    EXPECT_NEAR(bb_pose.x(), brute_pose.x(), 1e-9);
    EXPECT_NEAR(bb_pose.y(), brute_pose.y(), 1e-9);
    EXPECT_NEAR(bb_pose.rotation(), brute_pose.rotation(), 1e-9);
    EXPECT_NEAR(bb_pose.x(), truth_.x(), 0.06);
    EXPECT_NEAR(bb_pose.y(), truth_.y(), 0.06);
  }
}

TEST_F(ScanMatcherTest, BranchAndBoundFindsALargeOffsetAndRejectsAWrongPlace) {
  FastCorrelativeScanMatcherOptions options;
  options.linear_search_window = 3.0;
  options.angular_search_window = 0.5;
  const FastCorrelativeScanMatcher2D matcher(grid_, options);
  const PointCloud sparse = VoxelFilter(points_, 0.1);
  const Rigid2d initial(truth_.x() - 1.6, truth_.y() + 1.1, truth_.rotation() + 0.3);
  float score = 0.0f;
  Rigid2d found;
  ASSERT_TRUE(matcher.Match(initial, sparse, 0.6f, &score, &found));
  EXPECT_NEAR(found.x(), truth_.x(), 0.06);
  EXPECT_NEAR(found.y(), truth_.y(), 0.06);
  EXPECT_NEAR(found.rotation(), truth_.rotation(), 0.03);
  // A scan of a place the grid never saw does not reach a high score.
  SyntheticWorld other;
  other.AddBox(0, 0, 3, 3);
  const PointCloud alien = VoxelFilter(ScanToRangeData(other.Scan(Rigid2d(1.5, 1.5, 0)), {}).returns, 0.1);
  EXPECT_FALSE(matcher.Match(Rigid2d(6, 5, 0), alien, 0.6f, &score, &found));
}

}  // namespace
}  // namespace youbot::autonomy::slam
