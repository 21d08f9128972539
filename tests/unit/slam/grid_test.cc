#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "server/autonomy/slam/precomputation_grid_2d.h"
#include "server/autonomy/slam/probability_grid.h"
#include "server/autonomy/slam/probability_values.h"
#include "server/autonomy/slam/range_data_inserter_2d.h"
#include "server/autonomy/slam/submap_2d.h"

namespace youbot::autonomy::slam {
namespace {

MapLimits Limits(int w, int h, double res = 0.1) {
  MapLimits l;
  l.resolution = res;
  l.width = w;
  l.height = h;
  return l;
}

TEST(ProbabilityValues, RoundTripAndOddsTables) {
  for (float p : {0.1f, 0.3f, 0.5f, 0.77f, 0.9f}) {
    EXPECT_NEAR(ValueToProbability(ProbabilityToValue(p)), p, 1e-4);
  }
  EXPECT_EQ(ValueToProbability(kUnknownValue), kMinProbability);
  const auto hit = ComputeLookupTableToApplyOdds(Odds(0.55f));
  EXPECT_NEAR(ValueToProbability(hit[kUnknownValue] - kUpdateMarker), 0.55f, 1e-4);
  const uint16_t v = ProbabilityToValue(0.55f);
  EXPECT_NEAR(ValueToProbability(hit[v] - kUpdateMarker), ProbabilityFromOdds(Odds(0.55f) * Odds(0.55f)), 1e-4);
}

TEST(RangeDataInserter, HitsEndCellsAndClearsTheRayOnce) {
  ProbabilityGrid grid(Limits(40, 40));
  RangeData data;
  data.origin = Eigen::Vector2f(0.05f, 0.05f);
  data.returns = {Eigen::Vector2f(2.05f, 0.05f)};
  data.misses = {Eigen::Vector2f(0.05f, 1.55f)};
  const RangeDataInserter2D inserter;
  inserter.Insert(data, &grid);
  const MapLimits& l = grid.limits();
  EXPECT_NEAR(grid.GetProbability(l.CellIndex({2.05, 0.05})), 0.55, 1e-3);
  for (double x = 0.05; x < 2.0; x += 0.1) EXPECT_NEAR(grid.GetProbability(l.CellIndex({x, 0.05})), 0.49, 1e-3) << x;
  // A no-hit beam clears up to and including its end, and no obstacle is marked.
  EXPECT_NEAR(grid.GetProbability(l.CellIndex({0.05, 1.55})), 0.49, 1e-3);
  EXPECT_FALSE(grid.IsKnown(l.CellIndex({0.05, 1.75})));
  // The origin cell is shared by both beams but updated once.
  EXPECT_NEAR(grid.GetProbability(l.CellIndex({0.05, 0.05})), 0.49, 1e-3);
}

TEST(ProbabilityGrid, GrowsKeepingContentAndCrops) {
  ProbabilityGrid grid(Limits(10, 10));
  grid.SetProbability({3, 4}, 0.8f);
  grid.GrowLimits(Eigen::Vector2d(5.0, -3.0));
  EXPECT_GT(grid.limits().width, 10);
  EXPECT_NEAR(grid.GetProbability(grid.limits().CellIndex({0.35, 0.45})), 0.8, 1e-3);
  const ProbabilityGrid cropped = grid.ComputeCroppedGrid();
  EXPECT_EQ(cropped.limits().width, 3);
  EXPECT_EQ(cropped.limits().height, 3);
  EXPECT_NEAR(cropped.GetProbability(cropped.limits().CellIndex({0.35, 0.45})), 0.8, 1e-3);
}

TEST(PrecomputationGrid, EqualsTheNaiveBlockMaximum) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> p(0.1f, 0.9f);
  ProbabilityGrid grid(Limits(23, 17));
  for (int y = 0; y < 17; ++y) {
    for (int x = 0; x < 23; ++x) {
      if ((x * 7 + y * 3) % 5 != 0) grid.SetProbability({x, y}, p(rng));
    }
  }
  for (const int width : {1, 2, 4, 8}) {
    const PrecomputationGrid2D pre(grid, width);
    for (int y = -width - 1; y < 19; ++y) {
      for (int x = -width - 1; x < 25; ++x) {
        int expected = 0;
        for (int b = 0; b < width; ++b) {
          for (int a = 0; a < width; ++a) {
            const Eigen::Array2i c(x + a, y + b);
            if (grid.limits().Contains(c)) expected = std::max<int>(expected, PrecomputationGrid2D::ToValue(grid.GetProbability(c)));
          }
        }
        ASSERT_EQ(pre.GetValue({x, y}), expected) << "width " << width << " at " << x << "," << y;
      }
    }
  }
}

TEST(ActiveSubmaps, TwoOverlappingSubmapsAndFinishing) {
  SubmapsOptions options;
  options.num_range_data = 3;
  options.resolution = 0.1;
  ActiveSubmaps2D active(options);
  RangeData data;
  data.returns = {Eigen::Vector2f(1.0f, 0.0f)};
  std::vector<std::shared_ptr<const Submap2D>> first;
  for (int i = 0; i < 6; ++i) {
    const auto inserted = active.InsertRangeData(data);
    if (i == 0) first = inserted;
    if (i < 3) {
      EXPECT_EQ(inserted.size(), 1u);
    } else {
      EXPECT_EQ(inserted.size(), 2u);
    }
  }
  ASSERT_EQ(first.size(), 1u);
  EXPECT_TRUE(first[0]->finished());
  EXPECT_EQ(first[0]->num_range_data(), 6);
  const auto inserted = active.InsertRangeData(data);  // starts the third, drops the first
  EXPECT_EQ(inserted.size(), 2u);
  EXPECT_NE(inserted[0], first[0]);
  EXPECT_EQ(inserted[0]->num_range_data(), 4);
}

}  // namespace
}  // namespace youbot::autonomy::slam
