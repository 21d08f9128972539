// Mapping on synthetic scans and grids: the Bresenham ray tracer, scan insertion (a
// reading at range_max is free space and no hit), the log-odds grid (hysteresis,
// growth) and the inflation costmap (exact distances, Nav2-style costs, incremental
// updates equal to a rebuild).
#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "server/autonomy/mapping/costmap.h"
#include "server/autonomy/mapping/mapper.h"
#include "server/autonomy/mapping/occupancy_grid.h"
#include "server/autonomy/mapping/ray_tracer.h"
#include "server/autonomy/mapping/scan_inserter.h"
#include "tests/unit/mapping/test_grids.h"

namespace youbot::autonomy::mapping {
namespace {

using testing::TestGrid;

// A Hokuyo-like scan: 684 rays over 240 deg, every range `range`.
LidarScan UniformScan(float range, int rays = 684) {
  LidarScan scan;
  scan.angle_min = -2.0944;
  scan.angle_increment = 4.18879 / (rays - 1);
  scan.range_max = 5.0;
  scan.ranges.assign(rays, range);
  return scan;
}

// ---- Ray tracer -------------------------------------------------------------------------

TEST(RayTracer, VisitsEightConnectedCellsFromBeginToEnd) {
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> coordinate(-30, 30);
  for (int trial = 0; trial < 500; ++trial) {
    const Eigen::Vector2i a(coordinate(rng), coordinate(rng));
    const Eigen::Vector2i b(coordinate(rng), coordinate(rng));
    const auto cells = LineCells(a, b);
    ASSERT_FALSE(cells.empty());
    EXPECT_EQ(cells.front(), a);
    EXPECT_EQ(cells.back(), b);
    // One cell per step along the major axis: the digital line has no gaps or doubles.
    const Eigen::Vector2i d = (b - a).cwiseAbs();
    EXPECT_EQ(static_cast<int>(cells.size()), std::max(d.x(), d.y()) + 1);
    for (size_t i = 1; i < cells.size(); ++i) {
      const Eigen::Vector2i step = (cells[i] - cells[i - 1]).cwiseAbs();
      EXPECT_LE(step.maxCoeff(), 1);
      EXPECT_GE(step.maxCoeff(), 1);
    }
    // Every cell lies within half a cell of the true segment (perpendicular distance).
    const Eigen::Vector2d u = (b - a).cast<double>();
    for (const auto& c : cells) {
      if (u.norm() < 1e-9) continue;
      const Eigen::Vector2d w = (c - a).cast<double>();
      const double across = std::abs(u.x() * w.y() - u.y() * w.x()) / u.norm();
      EXPECT_LE(across, 0.75) << "cell (" << c.x() << ", " << c.y() << ")";
    }
  }
}

TEST(RayTracer, StopsWhenTheVisitorSaysSo) {
  int visited = 0;
  const bool finished = TraceLine({0, 0}, {10, 3}, [&](int, int) { return ++visited < 4; });
  EXPECT_FALSE(finished);
  EXPECT_EQ(visited, 4);
}

// ---- Scan insertion ---------------------------------------------------------------------

TEST(ScanInserter, ReadingAtRangeMaxIsFreeSpaceAndNoHit) {
  LogOddsGrid grid;
  ScanInserter inserter;
  const LidarScan scan = UniformScan(5.0f);
  inserter.Insert(scan, Eigen::Vector3d::Zero(), &grid);
  const auto& g = grid.geometry();
  int occupied = 0;
  for (int i = 0; i < g.size(); ++i) occupied += grid.IsOccupied(i);
  EXPECT_EQ(occupied, 0) << "a 5 m reading is no hit";
  // Every cell a ray crosses is free, out to 5 m (the end cell included), and so is
  // every cell inside the field of view: neighbouring rays leave no holes.
  for (size_t k = 0; k < scan.ranges.size(); k += 37) {
    const double a = scan.angle_min + k * scan.angle_increment;
    for (const auto& c : RayCells(g, Eigen::Vector2d::Zero(), 5.0 * Eigen::Vector2d(std::cos(a), std::sin(a)))) {
      ASSERT_TRUE(grid.IsFree(g.Index(c))) << "ray " << k << " cell " << c.x() << ", " << c.y();
    }
  }
  for (double a = -2.05; a <= 2.05; a += 0.01) {
    for (double r = 0.1; r < 4.95; r += 0.05) {
      const Eigen::Vector2i c = g.CellAt(r * Eigen::Vector2d(std::cos(a), std::sin(a)));
      ASSERT_TRUE(grid.IsFree(g.Index(c))) << "angle " << a << " range " << r;
    }
  }
  // Beyond range and behind the laser (outside the 240 deg field) stays unknown.
  EXPECT_TRUE(grid.IsUnknown(g.Index(g.CellAt({5.3, 0.0}))));
  EXPECT_TRUE(grid.IsUnknown(g.Index(g.CellAt({-2.0, 0.0}))));
  // No return at all (infinity, as some drivers report) is the same as range_max.
  LogOddsGrid grid2;
  ScanInserter inserter2;
  inserter2.Insert(UniformScan(std::numeric_limits<float>::infinity()), Eigen::Vector3d::Zero(), &grid2);
  EXPECT_TRUE(grid2.IsFree(grid2.geometry().Index(grid2.geometry().CellAt({4.9, 0.0}))));
  for (int i = 0; i < grid2.geometry().size(); ++i) ASSERT_FALSE(grid2.IsOccupied(i));
}

TEST(ScanInserter, HitMarksTheEndCellOccupiedAndTheRayFree) {
  LogOddsGrid grid;
  ScanInserter inserter;
  const LidarScan scan = UniformScan(2.02f);
  inserter.Insert(scan, Eigen::Vector3d::Zero(), &grid);
  const auto& g = grid.geometry();
  for (size_t k = 0; k < scan.ranges.size(); k += 41) {
    const double a = scan.angle_min + k * scan.angle_increment;
    const Eigen::Vector2d u(std::cos(a), std::sin(a));
    EXPECT_TRUE(grid.IsOccupied(g.Index(g.CellAt(2.02 * u)))) << a;
    EXPECT_TRUE(grid.IsFree(g.Index(g.CellAt(1.0 * u)))) << a;
    EXPECT_TRUE(grid.IsFree(g.Index(g.CellAt(1.9 * u)))) << a;
    EXPECT_TRUE(grid.IsUnknown(g.Index(g.CellAt(2.3 * u)))) << "behind the hit stays unknown";
  }
  // A reading just short of range_max is a hit.
  LogOddsGrid grid2;
  ScanInserter inserter2;
  const LidarScan far = UniformScan(4.97f);
  inserter2.Insert(far, Eigen::Vector3d::Zero(), &grid2);
  const double a = far.angle_min + 300 * far.angle_increment;
  EXPECT_TRUE(grid2.IsOccupied(grid2.geometry().Index(grid2.geometry().CellAt(4.97 * Eigen::Vector2d(std::cos(a), std::sin(a))))));
}

TEST(ScanInserter, EachCellGetsOneUpdatePerScanAndHitsWin) {
  LogOddsGrid grid;
  ScanInserter inserter(ScanInserterOptions{});
  // Many rays converge on the cells near the laser: they still move by one miss only.
  inserter.Insert(UniformScan(5.0f), Eigen::Vector3d::Zero(), &grid);
  const auto& g = grid.geometry();
  const float miss = static_cast<float>(std::log(0.42 / 0.58));
  EXPECT_NEAR(grid.log_odds(g.Index(g.CellAt({0.05, 0.0}))), miss, 1e-5);
  EXPECT_NEAR(grid.log_odds(g.Index(g.CellAt({3.0, 0.5}))), miss, 1e-5);
  // A cell that one ray ends in and another crosses counts as a hit.
  ScanPoints points;
  points.origin = {0.0, 0.0};
  points.ends = {{1.0, 0.0}, {2.0, 0.0}};
  points.hits = {1, 0};
  LogOddsGrid grid2;
  inserter.Insert(points, &grid2);
  const float hit = static_cast<float>(std::log(0.7 / 0.3));
  EXPECT_NEAR(grid2.log_odds(grid2.geometry().Index(grid2.geometry().CellAt({1.0, 0.0}))), hit, 1e-5);
}

TEST(ScanInserter, FollowsTheLaserMountAndTheBasePose) {
  LogOddsGrid grid;
  ScanInserter inserter;
  LidarScan scan = UniformScan(5.0f, 3);  // rays at -120, 0 and +120 deg
  scan.ranges = {5.0f, 1.02f, 5.0f};
  scan.mount = Eigen::Vector3d(0.25, 0.0, 0.0);
  const Eigen::Vector3d pose(2.02, 1.0, std::numbers::pi / 2);  // facing +y
  inserter.Insert(scan, pose, &grid);
  const auto& g = grid.geometry();
  // The laser sits 0.25 m ahead of the base centre: the hit is at (2.02, 1 + 0.25 + 1.02).
  EXPECT_TRUE(grid.IsOccupied(g.Index(g.CellAt({2.02, 2.27}))));
  EXPECT_TRUE(grid.IsFree(g.Index(g.CellAt({2.02, 1.8}))));
  EXPECT_TRUE(grid.IsUnknown(g.Index(g.CellAt({2.02, 1.1})))) << "behind the laser";
}

TEST(ScanInserter, GridGrowsAndKeepsCellsInPlace) {
  OccupancyGridOptions options;
  options.initial_half_extent = 1.0;
  options.growth_margin = 1.0;
  LogOddsGrid grid(options);
  ScanInserter inserter;
  LidarScan scan = UniformScan(0.52f);
  inserter.Insert(scan, Eigen::Vector3d::Zero(), &grid);
  const Eigen::Vector2d wall(0.52 * std::cos(scan.angle_min + 300 * scan.angle_increment),
                             0.52 * std::sin(scan.angle_min + 300 * scan.angle_increment));
  ASSERT_TRUE(grid.IsOccupied(grid.geometry().Index(grid.geometry().CellAt(wall))));
  const uint64_t geometry_version = grid.geometry_version();
  // A scan far to the left forces growth.
  inserter.Insert(UniformScan(5.0f), Eigen::Vector3d(-0.5, 0.0, std::numbers::pi), &grid);
  EXPECT_GT(grid.geometry_version(), geometry_version);
  EXPECT_LE(grid.geometry().origin.x(), -5.5);
  EXPECT_TRUE(grid.IsOccupied(grid.geometry().Index(grid.geometry().CellAt(wall))))
      << "old cells keep their place in the map frame";
  EXPECT_TRUE(grid.IsFree(grid.geometry().Index(grid.geometry().CellAt({-4.0, 0.0}))));
  // The known box follows the growth: it covers both scans.
  const CellBox& known = grid.known_box();
  EXPECT_LE(known.min.x(), grid.geometry().CellAt({-5.4, 0.0}).x());
  EXPECT_GE(known.max.x(), grid.geometry().CellAt(wall).x());
}

// ---- Log-odds grid ----------------------------------------------------------------------

TEST(LogOddsGrid, OccupiedWithHysteresisAndBoundedBelief) {
  LogOddsGrid grid;
  const int i = grid.geometry().Index(grid.geometry().CellAt({0.3, 0.3}));
  EXPECT_TRUE(grid.IsUnknown(i));
  EXPECT_EQ(grid.OccupancyValue(i), -1);
  grid.Update(i, 0.85f);
  EXPECT_TRUE(grid.IsOccupied(i));
  grid.Update(i, -0.5f);  // 0.35: still above release (-0.6)
  EXPECT_TRUE(grid.IsOccupied(i));
  grid.Update(i, -0.5f);  // -0.15: below the threshold, but not released yet
  EXPECT_TRUE(grid.IsOccupied(i));
  grid.Update(i, -0.5f);  // -0.65: released
  EXPECT_TRUE(grid.IsFree(i));
  grid.Update(i, 0.5f);  // -0.15: does not become occupied again below 0
  EXPECT_TRUE(grid.IsFree(i));
  // Clamped: many hits cannot make a cell deaf to later misses.
  for (int k = 0; k < 100; ++k) grid.Update(i, 0.85f);
  EXPECT_FLOAT_EQ(grid.log_odds(i), 3.5f);
  for (int k = 0; k < 7; ++k) grid.Update(i, -0.6f);
  EXPECT_TRUE(grid.IsFree(i));
  EXPECT_LT(grid.OccupancyValue(i), 50);
}

// ---- Costmap ----------------------------------------------------------------------------

TEST(Costmap, SquaredDistanceTransformMatchesBruteForce) {
  std::mt19937 rng(11);
  std::bernoulli_distribution obstacle(0.03);
  const int w = 37, h = 23;
  std::vector<uint8_t> grid(w * h);
  for (auto& c : grid) c = obstacle(rng);
  grid[5] = 1;
  const auto d2 = SquaredDistanceTransform(grid, w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double best = 1e30;
      for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i)
          if (grid[j * w + i]) best = std::min(best, double((x - i) * (x - i) + (y - j) * (y - j)));
      ASSERT_DOUBLE_EQ(d2[y * w + x], best) << x << ", " << y;
    }
}

TEST(Costmap, InflationFallsOffFromTheLethalRadius) {
  TestGrid t(40);
  t.FillFree(0, 0, t.width() - 1, t.height() - 1);
  t.SetOccupied(40, 40);
  t.grid().TakeObstacleChanges();
  CostmapOptions options;
  const InflationCostmap costmap = t.Costmap(options);
  const auto& g = costmap.geometry();
  EXPECT_EQ(costmap.cost(t.Index(40, 40)), InflationCostmap::kLethal);
  double last = 1e9;
  for (int dx = 1; dx < 30; ++dx) {
    const int i = t.Index(40 + dx, 40);
    const double d = dx * g.resolution;
    EXPECT_NEAR(costmap.distance(i), std::min(d, options.inflation_radius), 1e-5);
    const uint8_t c = costmap.cost(i);
    if (d <= options.lethal_radius) {
      EXPECT_EQ(c, InflationCostmap::kInscribed) << d;
      EXPECT_FALSE(costmap.IsTraversable(i));
    } else if (d < options.inflation_radius) {
      const double expected = 252.0 * std::exp(-options.cost_scaling_factor * (d - options.lethal_radius));
      EXPECT_NEAR(c, std::max(1.0, std::round(expected)), 1.0) << d;
      EXPECT_LE(c, last);
      EXPECT_TRUE(costmap.IsTraversable(i));
    } else {
      EXPECT_EQ(c, InflationCostmap::kFree) << d;
    }
    last = c;
  }
  // Diagonal distances are Euclidean, not Manhattan.
  EXPECT_NEAR(costmap.distance(t.Index(46, 48)), 10 * g.resolution, 1e-5);
  // Unknown cells are their own class, never traversable.
  TestGrid u(10);
  const InflationCostmap unknown = u.Costmap();
  EXPECT_EQ(unknown.cost(u.Index(3, 3)), InflationCostmap::kUnknown);
  EXPECT_FALSE(unknown.IsTraversable(u.Index(3, 3)));
  EXPECT_GE(costmap.circumscribed_cost(), 1);
  EXPECT_LT(costmap.circumscribed_cost(), InflationCostmap::kInscribed);
}

TEST(Costmap, IncrementalUpdateEqualsRebuild) {
  TestGrid t(50);
  t.FillFree(0, 0, t.width() - 1, t.height() - 1);
  InflationCostmap incremental;
  incremental.Rebuild(t.grid());
  t.grid().TakeObstacleChanges();
  t.grid().TakeStateChanges();
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> coordinate(0, 99);
  for (int round = 0; round < 30; ++round) {
    // Add a few obstacle cells and a short wall, remove a few, reveal some unknown.
    for (int k = 0; k < 4; ++k) t.SetOccupied(coordinate(rng), coordinate(rng));
    const int x = coordinate(rng), y = coordinate(rng);
    for (int k = 0; k < 8 && x + k < 100; ++k) t.SetOccupied(x + k, y);
    for (int k = 0; k < 3; ++k) {
      const int i = t.Index(coordinate(rng), coordinate(rng));
      if (t.grid().IsOccupied(i)) t.grid().Update(i, -20.0f);
    }
    incremental.Update(t.grid(), t.grid().TakeObstacleChanges(), t.grid().TakeStateChanges());
    const InflationCostmap rebuilt = t.Costmap();
    for (int i = 0; i < t.geometry().size(); ++i) {
      ASSERT_EQ(incremental.cost(i), rebuilt.cost(i)) << "round " << round << " cell " << i;
      ASSERT_NEAR(incremental.distance(i), rebuilt.distance(i), 1e-5);
    }
  }
}

// Every cell of `costmap` equals a costmap rebuilt from `grid`.
void ExpectEqualsRebuild(const InflationCostmap& costmap, const LogOddsGrid& grid, const std::string& where) {
  InflationCostmap rebuilt(costmap.options());
  rebuilt.Rebuild(grid);
  ASSERT_TRUE(costmap.geometry() == rebuilt.geometry()) << where;
  for (int i = 0; i < grid.geometry().size(); ++i) {
    ASSERT_EQ(costmap.cost(i), rebuilt.cost(i)) << where << " cell " << i;
    ASSERT_NEAR(costmap.distance(i), rebuilt.distance(i), 1e-5) << where << " cell " << i;
    ASSERT_EQ(costmap.unknown_near(i), rebuilt.unknown_near(i)) << where << " cell " << i;
  }
}

TEST(Costmap, GrowthEqualsRebuildOnRandomGrids) {
  for (uint32_t seed = 1; seed <= 12; ++seed) {
    std::mt19937 rng(seed);
    OccupancyGridOptions options;
    options.initial_half_extent = 1.5;
    options.growth_margin = std::uniform_real_distribution<double>(0.1, 1.2)(rng);
    LogOddsGrid grid(options);
    // Random known cells, free and occupied, some touching the grid's edge.
    std::bernoulli_distribution known(0.7), wall(0.08);
    for (int i = 0; i < grid.geometry().size(); ++i) {
      if (known(rng)) grid.Update(i, wall(rng) ? 10.0f : -10.0f);
    }
    InflationCostmap costmap;
    costmap.Rebuild(grid);
    grid.TakeObstacleChanges();
    grid.TakeStateChanges();
    std::uniform_real_distribution<double> coordinate(-4.0, 4.0);
    for (int round = 0; round < 4; ++round) {
      // Grow toward a random point (one side or two), then let the costmap follow.
      const Eigen::Vector2d p(coordinate(rng), coordinate(rng));
      if (!grid.EnsureContains(p, p)) continue;
      costmap.Grow(grid);
      ExpectEqualsRebuild(costmap, grid, "seed " + std::to_string(seed) + " round " + std::to_string(round));
      // Then ordinary updates in the new cells and the old ones.
      const auto& g = grid.geometry();
      std::uniform_int_distribution<int> cell(0, g.size() - 1);
      for (int k = 0; k < 200; ++k) grid.Update(cell(rng), wall(rng) ? 10.0f : -10.0f);
      costmap.Update(grid, grid.TakeObstacleChanges(), grid.TakeStateChanges());
      ExpectEqualsRebuild(costmap, grid, "update, seed " + std::to_string(seed) + " round " + std::to_string(round));
    }
  }
}

TEST(Costmap, GrowthToAnotherResolutionRecomputesAll) {
  OccupancyGridOptions fine;
  fine.initial_half_extent = 1.0;
  LogOddsGrid grid(fine);
  for (int i = 0; i < grid.geometry().size(); i += 7) grid.Update(i, 10.0f);
  InflationCostmap costmap;
  costmap.Rebuild(grid);
  OccupancyGridOptions coarse = fine;
  coarse.resolution = 0.1;
  LogOddsGrid other(coarse);
  for (int i = 0; i < other.geometry().size(); i += 5) other.Update(i, -10.0f);
  costmap.Grow(other);
  ExpectEqualsRebuild(costmap, other, "other resolution");
}

// ---- Mapper -----------------------------------------------------------------------------

TEST(Mapper, CostmapEqualsRebuildWhileTheGridGrows) {
  MapperOptions options;
  options.grid.initial_half_extent = 2.0;
  options.grid.growth_margin = 0.5;
  Mapper mapper(options);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> range(0.5f, 6.0f);
  int growths = 0;
  uint64_t geometry = mapper.grid().geometry_version();
  for (int k = 0; k < 40; ++k) {
    // The base drives along a line and turns; ranges vary (some past range_max).
    const Eigen::Vector3d pose(0.15 * k, 0.05 * k, 0.3 * k);
    LidarScan scan = UniformScan(1.0f, 120);
    for (float& r : scan.ranges) r = range(rng);
    mapper.ClearFootprint(pose);
    mapper.Insert(scan, pose);
    if (mapper.grid().geometry_version() != geometry) {
      ++growths;
      geometry = mapper.grid().geometry_version();
    }
    ExpectEqualsRebuild(mapper.costmap(), mapper.grid(), "scan " + std::to_string(k));
  }
  EXPECT_GE(growths, 3);
}


TEST(Mapper, KeepsTheCostmapInStepAndClearsTheFootprint) {
  Mapper mapper;
  const Eigen::Vector3d pose(0.0, 0.0, 0.0);
  mapper.ClearFootprint(pose);
  const auto& g = mapper.grid().geometry();
  EXPECT_TRUE(mapper.grid().IsFree(g.Index(g.CellAt({0.0, 0.0}))));
  EXPECT_TRUE(mapper.grid().IsFree(g.Index(g.CellAt({-0.12, 0.05}))));  // behind the laser, under the base
  LidarScan scan = UniformScan(1.52f);
  mapper.Insert(scan, pose);
  const auto& cg = mapper.costmap().geometry();
  const double a = scan.angle_min + 300 * scan.angle_increment;
  const Eigen::Vector2d u(std::cos(a), std::sin(a));
  EXPECT_EQ(mapper.costmap().CostAt(1.52 * u), InflationCostmap::kLethal);
  EXPECT_EQ(mapper.costmap().CostAt(1.3 * u), InflationCostmap::kInscribed);
  EXPECT_TRUE(mapper.costmap().IsTraversable(cg.Index(cg.CellAt(0.5 * u))));
  EXPECT_EQ(mapper.costmap().CostAt({-2.0, 0.0}), InflationCostmap::kUnknown);
  EXPECT_FALSE(mapper.TakeStateChanges().empty());
}

}  // namespace
}  // namespace youbot::autonomy::mapping
