// House generator: deterministic per seed, and every house follows the rules.
#include <algorithm>
#include <cmath>
#include <set>
#include <vector>

#include <gtest/gtest.h>

#include "sim/scenario/generator.h"
#include "sim/scenario/scenario.h"
#include "sim/world/occupancy_truth.h"

namespace youbot::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(GeneratorTest, DeterministicPerSeed) {
  for (uint32_t seed : {0u, 1u, 42u, 4000000000u}) {
    EXPECT_EQ(ScenarioToJson(GenerateHouse(seed)), ScenarioToJson(GenerateHouse(seed))) << seed;
  }
  EXPECT_NE(ScenarioToJson(GenerateHouse(1)), ScenarioToJson(GenerateHouse(2)));
}

TEST(GeneratorTest, OutputPassesTheLoader) {
  for (uint32_t seed = 0; seed < 60; ++seed) {
    const ScenarioResult r = ParseScenario(ScenarioToJson(GenerateHouse(seed)));
    EXPECT_TRUE(r.scenario) << "seed " << seed << ": " << r.error;
  }
}

double Bound(const Scenario& s, int axis, bool upper) {
  double v = upper ? -1e9 : 1e9;
  for (const Wall& w : s.walls) {
    for (const Eigen::Vector2d& p : {w.start, w.end}) v = upper ? std::max(v, p[axis]) : std::min(v, p[axis]);
  }
  return v;
}

class GeneratedHouse : public ::testing::TestWithParam<uint32_t> {
 protected:
  Scenario s = GenerateHouse(GetParam());
};

TEST_P(GeneratedHouse, SizeAndRooms) {
  EXPECT_NEAR(Bound(s, 0, true) - Bound(s, 0, false), 15.0, 0.2);
  EXPECT_NEAR(Bound(s, 1, true) - Bound(s, 1, false), 15.0, 0.2);
  EXPECT_GE(s.walls.size(), 12u);  // outer walls, corridor walls with doors, partitions
}

TEST_P(GeneratedHouse, ThreeTablesWithClearance) {
  ASSERT_EQ(s.tables.size(), 3u);
  std::set<TableKind> kinds;
  for (const Table& t : s.tables) {
    kinds.insert(t.kind);
    EXPECT_DOUBLE_EQ(t.radius, 0.40);
    EXPECT_DOUBLE_EQ(t.height, 0.185);
    for (size_t i = 0; i < s.walls.size(); ++i) {
      EXPECT_GE(DistanceToWall(s.walls[i], t.center), t.radius + 1.0 - 1e-9) << t.name << " vs walls[" << i << "]";
    }
    for (const Table& o : s.tables) {
      if (&o != &t) {
        EXPECT_GT((o.center - t.center).norm(), t.radius + o.radius + 2.0);
      }
    }
    EXPECT_GT(t.center.x(), Bound(s, 0, false));
    EXPECT_LT(t.center.x(), Bound(s, 0, true));
    EXPECT_GT(t.center.y(), Bound(s, 1, false));
    EXPECT_LT(t.center.y(), Bound(s, 1, true));
  }
  EXPECT_EQ(kinds.size(), 3u);
}

TEST_P(GeneratedHouse, ObjectsFollowTheirTableKind) {
  for (const Table& t : s.tables) {
    std::vector<const Object*> on;
    for (const Object& o : s.objects) {
      if (o.table == t.name) on.push_back(&o);
    }
    if (t.kind == TableKind::kEmpty) {
      EXPECT_TRUE(on.empty());
      continue;
    }
    ASSERT_EQ(on.size(), 5u) << t.name;
    int lying_or_tilted = 0;
    for (const Object* o : on) {
      EXPECT_DOUBLE_EQ(o->size.x(), 0.05);
      EXPECT_DOUBLE_EQ(o->size.y(), 0.05);
      EXPECT_GE(o->size.z(), 0.06);
      EXPECT_LE(o->size.z(), 0.12);
      EXPECT_LT((o->position.head<2>() - t.center).norm(), t.radius - 0.03);
      const bool standing = o->rpy.x() == 0 && o->rpy.y() == 0;
      if (standing) {
        EXPECT_NEAR(o->position.z(), t.height + o->size.z() / 2, 1e-9);
      }
      if (std::abs(o->rpy.x() - kPi / 2) < 1e-9) {
        EXPECT_NEAR(o->position.z(), t.height + o->size.x() / 2, 1e-9);
      }
      lying_or_tilted += !standing;
      // Nearest neighbour, and how far apart two touching footprints could be at most.
      const auto diagonal = [](const Object* x) {
        const bool up = x->rpy.x() == 0 && x->rpy.y() == 0;
        return up ? std::hypot(x->size.x(), x->size.y()) : std::hypot(x->size.x(), x->size.z());
      };
      double nearest = 1e9, touching = 0;
      for (const Object* p : on) {
        const double dist = (p->position.head<2>() - o->position.head<2>()).norm();
        if (p != o && dist < nearest) {
          nearest = dist;
          touching = 0.5 * (diagonal(o) + diagonal(p)) + 0.01;
        }
      }
      if (t.kind == TableKind::kEasy) {
        EXPECT_TRUE(standing) << o->name;
        EXPECT_GT(nearest, 0.12) << o->name << " stands too close to another";
      } else {
        EXPECT_LT(nearest, touching) << o->name << " is not packed";
      }
    }
    if (t.kind == TableKind::kHard) {
      EXPECT_GE(lying_or_tilted, 1);
    }
  }
}

TEST_P(GeneratedHouse, StartIsClearAndEveryFreeAreaIsReachable) {
  const Eigen::Vector2d start = s.robot_start.head<2>();
  for (const Wall& w : s.walls) EXPECT_GE(DistanceToWall(w, start), 0.8 - 1e-9);
  for (const Table& t : s.tables) EXPECT_GT((start - t.center).norm(), t.radius + 1.0);

  const OccupancyTruth g = ComputeOccupancyTruth(s, 0.05, 0.30);
  ASSERT_GT(g.reachable_count, 0u);
  // Every traversable cell inside the house can be reached from the start.
  size_t inside = 0;
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      const Eigen::Vector2d c = g.CellCenter(x, y);
      if (c.x() < Bound(s, 0, false) || c.x() > Bound(s, 0, true) || c.y() < Bound(s, 1, false) ||
          c.y() > Bound(s, 1, true)) {
        continue;
      }
      if (!g.traversable[g.Index(x, y)]) continue;
      ++inside;
      EXPECT_TRUE(g.reachable[g.Index(x, y)]) << "unreachable free cell at " << c.transpose();
      if (!g.reachable[g.Index(x, y)]) return;
    }
  }
  EXPECT_EQ(inside, g.reachable_count);
  // The swept free area is most of the house.
  EXPECT_GT(g.reachable_free_area(), 0.8 * 15 * 15);
  // The ring around each table is reachable.
  for (const Table& t : s.tables) {
    for (int k = 0; k < 16; ++k) {
      const double a = k * kPi / 8;
      int x = 0, y = 0;
      ASSERT_TRUE(g.CellOf(t.center + (t.radius + 0.6) * Eigen::Vector2d(std::cos(a), std::sin(a)), &x, &y));
      EXPECT_TRUE(g.reachable[g.Index(x, y)]) << t.name;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Seeds, GeneratedHouse, ::testing::Range(0u, 40u));

TEST(OccupancyTruthTest, SingleRoom) {
  Scenario s;
  s.walls = {Wall{{-2.05, -2}, {2.05, -2}}, Wall{{-2.05, 2}, {2.05, 2}}, Wall{{-2, -2}, {-2, 2}}, Wall{{2, -2}, {2, 2}}};
  s.tables = {Table{"a", {-20, 0}, TableKind::kEmpty}, Table{"b", {20, 0}, TableKind::kEasy},
              Table{"c", {0, 0}, TableKind::kHard}};
  s.robot_start = Eigen::Vector3d(1, 1, 0);
  const OccupancyTruth g = ComputeOccupancyTruth(s, 0.05, 0.3, 0.5);
  // Interior 3.9 x 3.9 m minus the table disc.
  const double interior = 3.9 * 3.9 - kPi * 0.4 * 0.4;
  EXPECT_NEAR(g.reachable_free_area(), interior, 0.06 * interior);
  int x = 0, y = 0;
  ASSERT_TRUE(g.CellOf({0, 0}, &x, &y));
  EXPECT_TRUE(g.occupied[g.Index(x, y)]);
  ASSERT_TRUE(g.CellOf({2.0, 0.0}, &x, &y));
  EXPECT_TRUE(g.occupied[g.Index(x, y)]);
  ASSERT_TRUE(g.CellOf({1.0, 0.0}, &x, &y));
  EXPECT_TRUE(g.reachable[g.Index(x, y)]);
  // A wall splitting the room in two leaves the far half unreachable.
  s.walls.push_back(Wall{{-0.5, -2}, {-0.5, 2}});
  const OccupancyTruth h = ComputeOccupancyTruth(s, 0.05, 0.3, 0.5);
  ASSERT_TRUE(h.CellOf({-1.5, 1.0}, &x, &y));
  EXPECT_FALSE(h.reachable[h.Index(x, y)]);
  EXPECT_LT(h.reachable_free_area(), 0.75 * g.reachable_free_area());
}

// A map in its own frame (rotated and shifted against the world) scored against the truth.
TEST(OccupancyTruthTest, ScoreCoverageCountsKnownCellsThroughTheMapFrame) {
  Scenario s;
  s.walls = {Wall{{-2.05, -2}, {2.05, -2}}, Wall{{-2.05, 2}, {2.05, 2}}, Wall{{-2, -2}, {-2, 2}}, Wall{{2, -2}, {2, 2}}};
  s.tables = {Table{"a", {-20, 0}, TableKind::kEmpty}, Table{"b", {20, 0}, TableKind::kEasy},
              Table{"c", {0, 0}, TableKind::kHard}};
  s.robot_start = Eigen::Vector3d(1, 1, kPi / 2);
  const OccupancyTruth g = ComputeOccupancyTruth(s, 0.05, 0.3, 0.5);
  ASSERT_GT(g.reachable_free_count, 1000u);
  // The map frame sits at the start pose (turned by 90 deg): world (x, y) is map (y - 1, 1 - x).
  const int n = 200;  // 10 x 10 m around the map origin
  std::vector<int8_t> cells(static_cast<size_t>(n) * n, -1);
  MapRaster map;
  map.resolution = 0.05;
  map.width = map.height = n;
  map.origin = Eigen::Vector2d(-5, -5);
  map.cells = cells.data();
  map.cell_count = cells.size();
  map.map_in_world = s.robot_start;
  CoverageScore none = ScoreCoverage(g, map);
  EXPECT_EQ(none.mapped_cells, 0u);
  EXPECT_DOUBLE_EQ(none.coverage, 0.0);
  EXPECT_NEAR(none.reachable_free_area, g.reachable_free_area(), 1e-9);
  // Mark known the map cells of world x > 0 (map y < 1): free, except a band that is occupied.
  for (int row = 0; row < n; ++row) {
    for (int col = 0; col < n; ++col) {
      const double my = -5 + (row + 0.5) * 0.05;
      if (my < 1.0) cells[static_cast<size_t>(row) * n + col] = my < 0.5 ? 0 : 100;
    }
  }
  const CoverageScore half = ScoreCoverage(g, map);
  size_t east = 0, east_free = 0;
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      const Eigen::Vector2d c = g.CellCenter(x, y);
      if (!g.reachable_free[g.Index(x, y)] || c.x() <= 0.0) continue;
      ++east;
      east_free += c.x() > 0.5;
    }
  }
  // Cells on the boundary lines may fall either side.
  EXPECT_NEAR(static_cast<double>(half.mapped_cells), static_cast<double>(east), 80.0);
  EXPECT_NEAR(static_cast<double>(half.mapped_free_cells), static_cast<double>(east_free), 80.0);
  EXPECT_NEAR(half.coverage, static_cast<double>(east) / g.reachable_free_count, 0.02);
  EXPECT_GT(half.coverage, 0.4);
  EXPECT_LT(half.coverage, 0.6);
  EXPECT_LT(half.free_coverage, half.coverage);
  EXPECT_NEAR(half.mapped_free_area, half.mapped_cells * 0.05 * 0.05, 1e-9);
  // All known: full coverage. A map too small for its size is not read.
  std::fill(cells.begin(), cells.end(), int8_t{0});
  EXPECT_DOUBLE_EQ(ScoreCoverage(g, map).coverage, 1.0);
  map.cell_count = 10;
  EXPECT_EQ(ScoreCoverage(g, map).mapped_cells, 0u);
}

TEST(OccupancyTruthTest, DefaultHouseReachable) {
  const ScenarioResult r = LoadScenarioFile(DefaultScenarioPath());
  ASSERT_TRUE(r.scenario) << r.error;
  const OccupancyTruth g = ComputeOccupancyTruth(*r.scenario);
  EXPECT_GT(g.reachable_free_area(), 0.85 * 15 * 15);
  size_t unreached = 0;
  for (size_t i = 0; i < g.traversable.size(); ++i) unreached += g.traversable[i] && !g.reachable[i];
  // Only the thin band outside the outer walls is traversable but unreachable.
  EXPECT_LT(static_cast<double>(unreached), 0.1 * static_cast<double>(g.reachable_count));
}

}  // namespace
}  // namespace youbot::sim
