#include "server/autonomy/perception/table_classifier.h"

#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "tests/unit/perception/synthetic_depth.h"

namespace youbot::autonomy::perception {
namespace {

using testing::CameraOptions;
using testing::FacingPose;
using testing::Lying;
using testing::RenderDepth;
using testing::Scene;
using testing::Standing;

// Scans from `views` robot poses, each at the given pans, stitched in the map frame.
MapCloud Look(const Scene& scene, const std::vector<Eigen::Vector3d>& poses, const std::vector<double>& pans,
              const CameraOptions& cam = {}) {
  std::vector<PosedCloud> clouds;
  uint32_t seed = cam.seed;
  for (const auto& pose : poses) {
    for (double pan : pans) {
      CameraOptions c = cam;
      c.seed = seed++;
      clouds.push_back({RenderDepth(scene, pose, pan, c), pose});
    }
  }
  return StitchClouds(clouds);
}

void Print(const TableAnalysis& a) {
  std::printf("table c=(%.4f %.4f) r=%.4f free=(%.4f %.4f) h=%.4f side=%d edge=%d top=%d cover=%.2f tol=%.4f\n",
              a.table.circle.center.x(), a.table.circle.center.y(), a.table.circle.radius, a.table.free_center.x(),
              a.table.free_center.y(), a.table.top_height, a.table.side_points, a.table.edge_points,
              a.table.top_points, a.table.arc_coverage, a.cluster_tolerance);
  for (const auto& e : a.objects) {
    std::printf("  obj c=(%.4f %.4f %.4f) h=%.4f len=%.3f fp=(%.3f %.3f) yaw=%.3f %s(%.2f box %.4f cyl %.4f inl %.2f) %s tilt=%.2f single=%d merged=%d n=%d\n",
                e.center.x(), e.center.y(), e.center.z(), e.height, e.length, e.footprint.x(), e.footprint.y(), e.yaw,
                ToString(e.shape), e.shape_confidence, e.box_rms, e.cylinder_rms, e.inlier_fraction,
                ToString(e.posture), e.tilt, e.single, e.from_merged, e.points);
  }
  std::printf("  kind %s conf %.2f (%s) gap %.3f merged %d\n", ToString(a.classification.kind), a.classification.confidence,
              a.classification.reason.c_str(), a.classification.evidence.min_gap, a.classification.evidence.merged_clusters);
}

TEST(TableAnalysis, Explore) {
  Scene easy;
  easy.table_center = {2.0, 1.0};
  easy.objects = {Standing(false, 2.1, 1.1, 0.1, 0.3), Standing(true, 1.9, 0.85, 0.07),
                  Standing(false, 1.85, 1.2, 0.12, -0.6)};
  Scene packed;
  packed.table_center = {2.0, 1.0};
  packed.objects = {Standing(false, 2.0, 1.0, 0.1, 0.0), Standing(true, 2.052, 1.0, 0.08),
                    Standing(false, 2.0, 1.052, 0.06, 0.0), Standing(true, 1.948, 0.99, 0.11)};
  Scene lying;
  lying.table_center = {2.0, 1.0};
  lying.objects = {Standing(false, 2.0, 1.0, 0.1, 0.2), Lying(true, 2.0, 1.087, 0.12, 0.2 + M_PI / 2),
                   Standing(true, 1.95, 0.95, 0.07)};
  Scene lean;
  lean.table_center = {2.0, 1.0};
  lean.objects = {Standing(false, 2.0, 1.0, 0.11, 0.0)};
  lean.objects.push_back(testing::Leaning(false, lean.objects[0], M_PI / 2, 0.08, 0.6));
  Scene apart_lying;
  apart_lying.table_center = {2.0, 1.0};
  apart_lying.objects = {Lying(false, 2.1, 1.0, 0.1, 0.4), Standing(true, 1.9, 1.0, 0.09)};
  for (const Scene* sc : {&easy, &packed, &lying, &lean, &apart_lying}) {
    for (double bearing : {0.4, 2.5}) {
      const auto pose = FacingPose(sc->table_center, 1.0, bearing);
      const MapCloud cloud = Look(*sc, {pose}, {0.0});
      const TableAnalysis a = AnalyzeTable(cloud, sc->table_center + Eigen::Vector2d(0.04, -0.03));
      ASSERT_TRUE(a.ok) << a.failure;
      Print(a);
    }
  }
}

}  // namespace
}  // namespace youbot::autonomy::perception
