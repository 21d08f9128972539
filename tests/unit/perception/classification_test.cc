// Table classification and object estimation on random scenes built like the scenario
// generator's, seen from random bearings with sensor noise.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "server/autonomy/perception/table_classifier.h"
#include "tests/unit/perception/random_scenes.h"

namespace youbot::autonomy::perception {
namespace {

using namespace testing;

MapCloud Look(const Scene& scene, const std::vector<Eigen::Vector3d>& poses, const CameraOptions& cam) {
  std::vector<PosedCloud> clouds;
  uint32_t seed = cam.seed;
  for (const auto& pose : poses) {
    CameraOptions c = cam;
    c.seed = seed++;
    clouds.push_back({RenderDepth(scene, pose, 0.0, c), pose});
  }
  return StitchClouds(clouds);
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5))];
}

double AngleDiff(double a, double b, double period) {
  double d = std::fmod(a - b, period);
  if (d < -period / 2) d += period;
  if (d >= period / 2) d -= period;
  return std::abs(d);
}

struct Case {
  TableKind truth;
  Scene scene;
  std::vector<Placed> placed;
};

Case MakeCase(TableKind kind, uint32_t seed) {
  SceneRng rng(seed * 7919 + static_cast<uint32_t>(kind));
  const Eigen::Vector2d c(rng.Uniform(-3, 3), rng.Uniform(-3, 3));
  Case k;
  k.truth = kind;
  if (kind == TableKind::kEasy) k.placed = EasyObjects(rng, c, 5);
  if (kind == TableKind::kHard) k.placed = HardObjects(rng, c, 5);
  k.scene = MakeScene(c, k.placed);
  return k;
}

std::string Describe(const TableAnalysis& a, const Case* k) {
  std::string out;
  char buf[400];
  for (const auto& e : a.objects) {
    std::snprintf(buf, sizeof buf, "\n  obj (%.3f %.3f) h=%.3f len=%.3f fp=(%.3f %.3f) %s %s tilt=%.2f inl=%.2f single=%d merged=%d n=%d",
                  e.center.x(), e.center.y(), e.height, e.length, e.footprint.x(), e.footprint.y(), ToString(e.shape),
                  ToString(e.posture), e.tilt, e.inlier_fraction, e.single, e.from_merged, e.points);
    out += buf;
  }
  if (k) {
    for (const auto& p : k->placed) {
      std::snprintf(buf, sizeof buf, "\n  truth (%.3f %.3f) h=%.3f %s %s", p.center.x(), p.center.y(), p.object.size.z(),
                    p.object.cylinder ? "cylinder" : "box", p.standing ? "standing" : "not standing");
      out += buf;
    }
  }
  return out;
}

TableAnalysis Analyze(const Case& k, uint32_t seed, int views, const CameraOptions& cam_in) {
  SceneRng rng(seed + 1000);
  const double bearing = rng.Uniform(-M_PI, M_PI);
  std::vector<Eigen::Vector3d> poses;
  for (int v = 0; v < views; ++v) poses.push_back(FacingPose(k.scene.table_center, 1.0, bearing + v * 2 * M_PI / 3));
  CameraOptions cam = cam_in;
  cam.seed = seed;
  const MapCloud cloud = Look(k.scene, poses, cam);
  const Eigen::Vector2d prior = k.scene.table_center + Eigen::Vector2d(rng.Uniform(-0.05, 0.05), rng.Uniform(-0.05, 0.05));
  return AnalyzeTable(cloud, prior);
}

struct Confusion {
  int m[4][4] = {};
  int errors = 0;
  void Add(TableKind truth, TableKind got) {
    ++m[static_cast<int>(truth)][static_cast<int>(got)];
    errors += truth != got;
  }
  void Print(const char* title) const {
    std::printf("%s (rows truth empty/easy/hard, cols predicted unknown/empty/easy/hard)\n", title);
    for (int t = 1; t < 4; ++t) std::printf("  %6s: %3d %3d %3d %3d\n", ToString(static_cast<TableKind>(t)), m[t][0], m[t][1], m[t][2], m[t][3]);
  }
};

void RunConfusion(int views, const CameraOptions& cam, int seeds, const char* title) {
  Confusion conf;
  double min_conf = 1.0;
  std::vector<double> center_err, radius_err;
  for (uint32_t seed = 1; seed <= static_cast<uint32_t>(seeds); ++seed) {
    for (TableKind kind : {TableKind::kEmpty, TableKind::kEasy, TableKind::kHard}) {
      const Case k = MakeCase(kind, seed);
      const TableAnalysis a = Analyze(k, seed, views, cam);
      ASSERT_TRUE(a.ok) << a.failure;
      conf.Add(kind, a.classification.kind);
      if (kind == a.classification.kind) min_conf = std::min(min_conf, a.classification.confidence);
      EXPECT_EQ(a.classification.kind, kind)
          << title << " seed " << seed << " truth " << ToString(kind) << ": " << a.classification.reason
          << " gap " << a.classification.evidence.min_gap << Describe(a, &k);
      center_err.push_back((a.table.circle.center - k.scene.table_center).norm());
      radius_err.push_back(std::abs(a.table.circle.radius - kTableRadius));
    }
  }
  conf.Print(title);
  std::printf("  table centre error p50 %.1f mm p95 %.1f mm max %.1f mm; radius error p50 %.1f mm max %.1f mm; "
              "lowest confidence of a right answer %.2f\n",
              1e3 * Percentile(center_err, 0.5), 1e3 * Percentile(center_err, 0.95), 1e3 * Percentile(center_err, 1.0),
              1e3 * Percentile(radius_err, 0.5), 1e3 * Percentile(radius_err, 1.0), min_conf);
  EXPECT_LT(Percentile(center_err, 1.0), 0.01);
  EXPECT_LT(Percentile(radius_err, 1.0), 0.01);
}

TEST(Classification, OneViewDefaultSensor) { RunConfusion(1, CameraOptions{}, 15, "one view, 128 px, pi/4"); }

TEST(Classification, ThreeViewsStitched) { RunConfusion(3, CameraOptions{}, 8, "three views stitched"); }

TEST(Classification, CoarseSensorMoreNoise) {
  CameraOptions cam;
  cam.pixels = 96;
  cam.noise = 0.004;
  RunConfusion(1, cam, 10, "one view, 96 px, 4 mm noise");
}

TEST(ObjectEstimation, EasyTableAccuracy) {
  std::vector<double> center_err, height_err, yaw_err;
  int shapes = 0, shapes_right = 0, found = 0, total = 0;
  for (uint32_t seed = 1; seed <= 20; ++seed) {
    const Case k = MakeCase(TableKind::kEasy, seed);
    // Two views from opposite sides, as a mission that walks around the table would take.
    SceneRng rng(seed + 1000);
    const double bearing = rng.Uniform(-M_PI, M_PI);
    CameraOptions cam;
    cam.seed = seed;
    const MapCloud cloud = Look(k.scene, {FacingPose(k.scene.table_center, 1.0, bearing),
                                          FacingPose(k.scene.table_center, 1.0, bearing + M_PI)}, cam);
    const TableAnalysis a = AnalyzeTable(cloud, k.scene.table_center);
    ASSERT_TRUE(a.ok);
    for (const Placed& p : k.placed) {
      ++total;
      const ObjectEstimate* best = nullptr;
      for (const auto& e : a.objects) {
        if (!best || (e.center.head<2>() - p.center).norm() < (best->center.head<2>() - p.center).norm()) best = &e;
      }
      if (!best || (best->center.head<2>() - p.center).norm() > 0.03) continue;
      ++found;
      center_err.push_back((best->center.head<2>() - p.center).norm());
      height_err.push_back(std::abs(best->height - p.object.size.z()));
      ++shapes;
      shapes_right += (best->shape == ObjectShape::kCylinder) == p.object.cylinder;
      if (!p.object.cylinder && best->shape == ObjectShape::kBox) yaw_err.push_back(AngleDiff(best->yaw, p.angle, M_PI / 2));
      EXPECT_EQ(best->posture, ObjectPosture::kStanding);
    }
  }
  std::printf("easy objects: found %d/%d, shape right %d/%d; centre error p50 %.1f p95 %.1f mm; height error p50 %.1f "
              "p95 %.1f mm; box yaw error p50 %.1f p95 %.1f deg\n",
              found, total, shapes_right, shapes, 1e3 * Percentile(center_err, 0.5), 1e3 * Percentile(center_err, 0.95),
              1e3 * Percentile(height_err, 0.5), 1e3 * Percentile(height_err, 0.95),
              Percentile(yaw_err, 0.5) * 180 / M_PI, Percentile(yaw_err, 0.95) * 180 / M_PI);
  EXPECT_GE(found, total * 95 / 100);
  EXPECT_GE(shapes_right, shapes * 9 / 10);
  EXPECT_LT(Percentile(center_err, 0.95), 0.006);
  EXPECT_LT(Percentile(height_err, 0.95), 0.006);
  EXPECT_LT(Percentile(yaw_err, 0.95), 8 * M_PI / 180);
}

}  // namespace
}  // namespace youbot::autonomy::perception
