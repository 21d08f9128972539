// One object fitted twice: two standing estimates a centimetre or two apart overlap more
// than two real objects can, and read as touching objects (an EASY table called HARD).
// MergeDuplicates merges them; truly touching objects (the HARD tables' 2 mm gaps) stay
// apart.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "server/autonomy/perception/table_classifier.h"
#include "tests/unit/perception/synthetic_depth.h"

namespace youbot::autonomy::perception {
namespace {

using testing::FacingPose;
using testing::RenderDepth;
using testing::Scene;
using testing::SceneObject;
using testing::Standing;

MapCloud Look(const Scene& scene, const Eigen::Vector3d& pose, const std::vector<double>& pans) {
  std::vector<PosedCloud> clouds;
  uint32_t seed = 11;
  for (double pan : pans) {
    testing::CameraOptions c;
    c.seed = seed++;
    clouds.push_back({RenderDepth(scene, pose, pan, c), pose});
  }
  return StitchClouds(clouds);
}

Scene At(std::vector<SceneObject> objects) {
  Scene s;
  s.table_center = {2.0, 1.0};
  s.objects = std::move(objects);
  return s;
}

// The points of one object of an analysis, split by the side of a vertical plane through
// its centre: each half alone is fitted as an object of its own, about a centimetre away
// from the whole one.
struct Halves {
  std::vector<int> near, far;
};

Halves Split(const TableAnalysis& a, const ObjectEstimate& e, const Eigen::Vector2d& normal) {
  Halves h;
  for (int i : e.indices) {
    const Eigen::Vector2d d = a.object_points[static_cast<size_t>(i)].head<2>() - e.center.head<2>();
    (d.dot(normal) < 0 ? h.near : h.far).push_back(i);
  }
  return h;
}

// The failure from the tables bench (seed 4, one view): an EASY table whose box was
// estimated twice, the two estimates about 2 cm apart; the gap cue then reads touching
// objects. Here the second estimate is the box fitted to a part of its own points.
TEST(DuplicateObjects, OneBoxFittedTwiceIsMergedAndTheTableStaysEasy) {
  int cases = 0, duplicated = 0;
  for (double yaw : {0.2, 0.7, -0.4}) {
    for (double bearing : {0.3, 2.2, -1.5}) {
      const Scene s = At({Standing(false, 2.05, 1.02, 0.1, yaw), Standing(true, 1.85, 0.85, 0.08)});
      const Eigen::Vector3d pose = FacingPose(s.table_center, 1.0, bearing);
      const MapCloud cloud = Look(s, pose, {0.0});
      TableAnalysis a = AnalyzeTable(cloud, s.table_center);
      ASSERT_TRUE(a.ok) << a.failure;
      ASSERT_EQ(a.objects.size(), 2u);
      ASSERT_EQ(a.classification.kind, TableKind::kEasy) << a.classification.reason;
      size_t box = 0;
      for (size_t k = 0; k < a.objects.size(); ++k) {
        if ((a.objects[k].center.head<2>() - Eigen::Vector2d(2.05, 1.02)).norm() < 0.02) box = k;
      }
      // A second estimate of the box from the points on one side of its centre (the faces
      // seen at one end of the box), beside the estimate from all of them.
      const Eigen::Vector2d across(-std::sin(bearing), std::cos(bearing));
      const Halves halves = Split(a, a.objects[box], across);
      const std::vector<int>& part = halves.near.size() > halves.far.size() ? halves.near : halves.far;
      std::vector<Eigen::Vector3d> views;
      for (size_t i = 0; i < a.object_points.size(); ++i) views.push_back(cloud.viewpoints[0]);
      ObjectEstimate twice = EstimateObject(a.object_points, part, a.table.top_height, views);
      if (twice.posture != ObjectPosture::kStanding) continue;
      const double apart = (twice.center - a.objects[box].center).head<2>().norm();
      ++cases;
      std::vector<ObjectEstimate> objects = a.objects;
      objects.push_back(twice);
      const TableClassification before = ClassifyTable(objects, 2, 0);
      if (apart > 0.005 && before.kind == TableKind::kHard) ++duplicated;
      const int merges = MergeDuplicates(a.object_points, a.table.top_height, views, {}, &objects);
      EXPECT_EQ(merges, 1) << "yaw " << yaw << " bearing " << bearing << ", apart " << apart;
      ASSERT_EQ(objects.size(), 2u);
      const TableClassification after = ClassifyTable(objects, 2, 0);
      EXPECT_EQ(after.kind, TableKind::kEasy) << after.reason;
      EXPECT_LT((objects[0].center.head<2>() - Eigen::Vector2d(2.05, 1.02)).norm(), 0.008);
    }
  }
  std::printf("one box fitted twice: %d cases, %d read HARD before merging\n", cases, duplicated);
  EXPECT_GE(cases, 6);
  EXPECT_GE(duplicated, cases / 2) << "the duplicates reproduce the failure";
}

// Truly touching objects (2 mm apart, as the generator packs HARD tables) are not merged.
TEST(DuplicateObjects, TouchingObjectsAreNotMerged) {
  for (double bearing : {0.4, 2.5, -1.9}) {
    for (bool cylinder : {false, true}) {
      const Scene s = At({Standing(false, 2.0, 1.0, 0.1, 0.0), Standing(cylinder, 2.052, 1.0, 0.08, 0.3),
                          Standing(false, 2.0, 1.052, 0.06, 0.0)});
      const MapCloud cloud = Look(s, FacingPose(s.table_center, 1.0, bearing), {-0.2, 0.0, 0.2});
      const TableAnalysis a = AnalyzeTable(cloud, s.table_center);
      ASSERT_TRUE(a.ok);
      EXPECT_EQ(a.classification.kind, TableKind::kHard) << bearing << " " << a.classification.reason;
      std::vector<ObjectEstimate> objects = a.objects;
      std::vector<Eigen::Vector3d> views(a.object_points.size(), cloud.viewpoints[0]);
      EXPECT_EQ(MergeDuplicates(a.object_points, a.table.top_height, views, {}, &objects), 0) << bearing;
      EXPECT_EQ(objects.size(), a.objects.size());
    }
  }
  // Model footprints that touch or barely overlap (estimation error) are left alone.
  std::vector<Eigen::Vector3d> none;
  std::vector<ObjectEstimate> objects(2);
  objects[0].shape = objects[1].shape = ObjectShape::kBox;
  objects[0].center = {0.0, 0.0, 0.23};
  objects[1].center = {0.045, 0.0, 0.23};  // 5 mm overlap
  EXPECT_EQ(MergeDuplicates(none, 0.185, none, {}, &objects), 0);
  EXPECT_EQ(objects.size(), 2u);
}

}  // namespace
}  // namespace youbot::autonomy::perception
