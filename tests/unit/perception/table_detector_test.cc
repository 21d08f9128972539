#include "server/autonomy/perception/table_detector.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "tests/unit/perception/synthetic_map.h"

namespace youbot::autonomy::perception {
namespace {

using testing::MapWorld;
using testing::SyntheticWorld;

// Viewpoints on a ring around `c` (the robot drives around each table).
std::vector<Eigen::Vector2d> Around(const Eigen::Vector2d& c, double r, int n) {
  std::vector<Eigen::Vector2d> v;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    v.push_back(c + r * Eigen::Vector2d(std::cos(a), std::sin(a)));
  }
  return v;
}

// The candidate nearest to `truth`, and its rank.
std::pair<int, const TableCandidate*> Find(const std::vector<TableCandidate>& c, const Eigen::Vector2d& truth,
                                           double tol = 0.1) {
  for (size_t i = 0; i < c.size(); ++i) {
    if ((c[i].center - truth).norm() < tol) return {static_cast<int>(i), &c[i]};
  }
  return {-1, nullptr};
}

TEST(TableDetector, FullCircleInRoom) {
  SyntheticWorld w;
  w.AddRoom(0, 0, 5, 4);
  const Eigen::Vector2d t(2.3, 1.9);
  w.AddDisc(t, 0.4);
  const GridMap map = MapWorld(w, Around(t, 1.2, 6), -0.5, -0.5, 5.5, 4.5);
  TableDetectorDebug dbg;
  const auto c = DetectTableCandidates(map, {}, &dbg);
  ASSERT_FALSE(c.empty());
  EXPECT_LT((c[0].center - t).norm(), 0.02) << c[0].center.transpose();
  EXPECT_NEAR(c[0].radius, 0.40, 0.03);
  EXPECT_GT(c[0].support, 0.9);
  EXPECT_GT(cv::countNonZero(dbg.walls), 0);
  // Walls do not produce candidates.
  for (size_t i = 1; i < c.size(); ++i) EXPECT_LT(c[i].score, 0.5 * c[0].score);
}

TEST(TableDetector, PartialArcFromOneSide) {
  SyntheticWorld w;
  w.AddRoom(0, 0, 6, 5);
  const Eigen::Vector2d t(3.7, 2.6);
  w.AddDisc(t, 0.4);
  // One viewpoint: about 130 degrees of the table's outline are visible.
  const GridMap map = MapWorld(w, {{2.0, 1.5}}, -0.5, -0.5, 6.5, 5.5);
  const auto c = DetectTableCandidates(map);
  const auto [rank, found] = Find(c, t);
  ASSERT_EQ(rank, 0);
  EXPECT_LT((found->center - t).norm(), 0.03);
  EXPECT_GT(found->support, 0.25);
  EXPECT_LT(found->support, 0.6);
}

TEST(TableDetector, QuarterArcStillCounts) {
  SyntheticWorld w;
  const Eigen::Vector2d t(1.0, 1.0);
  w.AddDisc(t, 0.4);
  // A far viewpoint sees only a narrow arc; crop the map's free space to one quadrant.
  GridMap map = MapWorld(w, {{1.0 + 1.5, 1.0 + 1.5}}, -0.5, -0.5, 3.5, 3.5);
  const auto c = DetectTableCandidates(map);
  const auto [rank, found] = Find(c, t);
  ASSERT_EQ(rank, 0);
  EXPECT_LT((found->center - t).norm(), 0.05);
}

TEST(TableDetector, WallsNearbyAndClutter) {
  SyntheticWorld w;
  w.AddRoom(0, 0, 4, 4);
  const Eigen::Vector2d t(0.75, 0.8);  // only 0.3 m between the table edge and two walls
  w.AddDisc(t, 0.4);
  w.AddBox({2.8, 2.9}, 0.2);   // a cabinet
  w.AddBox({3.2, 1.0}, 0.05);  // small obstacles
  w.AddDisc({2.0, 3.3}, 0.03);
  w.AddDisc({2.3, 3.3}, 0.03);
  GridMap map = MapWorld(w, {{2.0, 1.8}, {1.6, 0.5}, {0.6, 1.8}, {3.0, 2.0}}, -0.5, -0.5, 4.5, 4.5);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.1, 3.9);
  for (int i = 0; i < 60; ++i) testing::MarkOccupied(&map, {u(rng), u(rng)});  // speckle
  const auto c = DetectTableCandidates(map);
  const auto [rank, found] = Find(c, t);
  ASSERT_EQ(rank, 0);
  EXPECT_LT((found->center - t).norm(), 0.03);
}

TEST(TableDetector, ThreeTablesInAHouse) {
  SyntheticWorld w;
  // Three rooms along a corridor, doors as gaps.
  w.AddWall({0, 0}, {12, 0});
  w.AddWall({0, 0}, {0, 8});
  w.AddWall({12, 0}, {12, 8});
  w.AddWall({0, 8}, {12, 8});
  w.AddWall({4, 0}, {4, 4});
  w.AddWall({8, 0}, {8, 4});
  w.AddWall({0, 4}, {1.5, 4});
  w.AddWall({2.7, 4}, {5.5, 4});
  w.AddWall({6.7, 4}, {9.5, 4});
  w.AddWall({10.7, 4}, {12, 4});
  const std::vector<Eigen::Vector2d> tables = {{2.1, 1.9}, {6.3, 2.2}, {9.8, 1.7}};
  for (const auto& t : tables) w.AddDisc(t, 0.4);
  std::vector<Eigen::Vector2d> views;
  for (const auto& t : tables) {
    for (const auto& v : Around(t, 1.1, 4)) views.push_back(v);
  }
  views.push_back({3, 6});
  views.push_back({9, 6});
  const GridMap map = MapWorld(w, views, -0.5, -0.5, 12.5, 8.5);
  TableDetectorDebug dbg;
  const auto t0 = std::chrono::steady_clock::now();
  const auto c = DetectTableCandidates(map, {}, &dbg);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  RecordProperty("detect_ms", std::to_string(ms));
  std::printf("house map %dx%d: %.1f ms, %d Hough candidates at threshold %.1f, %d ring seeds\n", map.width,
              map.height, ms, dbg.hough_candidates, dbg.accumulator_threshold, dbg.vote_candidates);
  EXPECT_GE(dbg.hough_candidates, 3);
  ASSERT_GE(c.size(), 3u);
  for (const auto& t : tables) {
    const auto [rank, found] = Find(c, t);
    ASSERT_GE(rank, 0) << t.transpose();
    EXPECT_LT(rank, 3) << t.transpose();
    EXPECT_LT((found->center - t).norm(), 0.02);
    EXPECT_NEAR(found->radius, 0.4, 0.03);
  }
  // Whatever comes after the three tables is clearly weaker.
  if (c.size() > 3) {
    EXPECT_LT(c[3].score, 0.5 * c[2].score);
  }
  // HoughCircles alone (no ring-accumulator seeds) finds them too.
  TableDetectorOptions hough_only;
  hough_only.ring_vote_candidates = 0;
  const auto h = DetectTableCandidates(map, hough_only);
  for (const auto& t : tables) EXPECT_LT(Find(h, t).first, 3) << t.transpose();
}

TEST(TableDetector, FineResolutionMap) {
  SyntheticWorld w;
  w.AddRoom(0, 0, 4, 4);
  const Eigen::Vector2d t(2.0, 2.1);
  w.AddDisc(t, 0.4);
  testing::LidarOptions lidar;
  lidar.rays = 2880;
  const GridMap map = MapWorld(w, Around(t, 1.1, 4), -0.2, -0.2, 4.2, 4.2, 0.025, lidar);
  const auto c = DetectTableCandidates(map);
  ASSERT_FALSE(c.empty());
  EXPECT_LT((c[0].center - t).norm(), 0.015);
  EXPECT_NEAR(c[0].radius, 0.4, 0.02);
}

TEST(TableDetector, EmptyRoomYieldsNothingStrong) {
  SyntheticWorld w;
  w.AddRoom(0, 0, 5, 5);
  w.AddWall({2.5, 0}, {2.5, 2.0});
  const GridMap map = MapWorld(w, {{1, 1}, {4, 4}, {1, 4}}, -0.5, -0.5, 5.5, 5.5);
  const auto c = DetectTableCandidates(map);
  for (const auto& k : c) EXPECT_LT(k.support, 0.5);
}

TEST(TableDetector, InvalidMapIsHandled) {
  GridMap map;
  EXPECT_TRUE(DetectTableCandidates(map).empty());
  map.width = 10;
  map.height = 10;
  map.cells.assign(50, 0);  // wrong size
  EXPECT_TRUE(DetectTableCandidates(map).empty());
}

TEST(TableDetector, CvMatOverloadMatches) {
  SyntheticWorld w;
  w.AddRoom(0, 0, 4, 4);
  const Eigen::Vector2d t(1.8, 2.2);
  w.AddDisc(t, 0.4);
  const GridMap map = MapWorld(w, Around(t, 1.0, 3), 0, 0, 4, 4);
  cv::Mat cells(map.height, map.width, CV_8S, const_cast<int8_t*>(map.cells.data()));
  const auto a = DetectTableCandidates(map);
  const auto b = DetectTableCandidates(cells, map.resolution, map.origin);
  ASSERT_FALSE(a.empty());
  ASSERT_EQ(a.size(), b.size());
  EXPECT_NEAR((a[0].center - b[0].center).norm(), 0.0, 1e-12);
}

}  // namespace
}  // namespace youbot::autonomy::perception
