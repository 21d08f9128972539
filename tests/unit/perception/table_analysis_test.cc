#include "server/autonomy/perception/table_classifier.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "server/autonomy/perception/perception_json.h"
#include "tests/unit/perception/synthetic_depth.h"

namespace youbot::autonomy::perception {
namespace {

using testing::CameraOptions;
using testing::FacingPose;
using testing::Lying;
using testing::RenderDepth;
using testing::Scene;
using testing::SceneObject;
using testing::Standing;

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

double AngleDiff(double a, double b, double period) {
  double d = std::fmod(a - b, period);
  if (d < -period / 2) d += period;
  if (d >= period / 2) d -= period;
  return std::abs(d);
}

Scene At(std::vector<SceneObject> objects, Eigen::Vector2d c = {2.0, 1.0}) {
  Scene s;
  s.table_center = c;
  s.objects = std::move(objects);
  return s;
}

TEST(TableAnalysis, HandPickedScenesFromTwoSides) {
  const SceneObject support = Standing(false, 2.0, 1.0, 0.11, 0.0);
  struct Named {
    const char* name;
    Scene scene;
    TableKind kind;
  };
  const std::vector<Named> cases = {
      {"empty", At({}), TableKind::kEmpty},
      {"easy", At({Standing(false, 2.1, 1.1, 0.1, 0.3), Standing(true, 1.9, 0.85, 0.07), Standing(false, 1.85, 1.2, 0.12, -0.6)}),
       TableKind::kEasy},
      {"packed", At({Standing(false, 2.0, 1.0, 0.1, 0.0), Standing(true, 2.052, 1.0, 0.08), Standing(false, 2.0, 1.052, 0.06, 0.0),
                     Standing(true, 1.948, 0.99, 0.11)}),
       TableKind::kHard},
      {"lying next to others", At({Standing(false, 2.0, 1.0, 0.1, 0.2), Lying(true, 2.0, 1.087, 0.12, 0.2 + M_PI / 2),
                                   Standing(true, 1.95, 0.95, 0.07)}),
       TableKind::kHard},
      {"leaning", At({support, testing::Leaning(false, support, M_PI / 2, 0.08, 0.6)}), TableKind::kHard},
      {"lying apart", At({Lying(false, 2.1, 1.0, 0.1, 0.4), Standing(true, 1.9, 1.0, 0.09)}), TableKind::kHard},
      {"single standing", At({Standing(true, 2.05, 0.95, 0.06)}), TableKind::kEasy},
  };
  for (const Named& c : cases) {
    for (double bearing : {0.4, 2.5, -1.9}) {
      const MapCloud cloud = Look(c.scene, {FacingPose(c.scene.table_center, 1.0, bearing)}, {0.0});
      const TableAnalysis a = AnalyzeTable(cloud, c.scene.table_center + Eigen::Vector2d(0.04, -0.03));
      ASSERT_TRUE(a.ok) << a.failure;
      EXPECT_EQ(a.classification.kind, c.kind) << c.name << " from " << bearing << ": " << a.classification.reason;
      EXPECT_GT(a.classification.confidence, 0.6) << c.name;
    }
  }
}

TEST(TableAnalysis, EmptyTableWithSpeckleStaysEmpty) {
  const Scene s = At({});
  MapCloud cloud = Look(s, {FacingPose(s.table_center, 1.0, 0.3)}, {0.0});
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-0.3, 0.3), z(0.2, 0.3);
  for (int i = 0; i < 10; ++i) {  // isolated spurious returns above the top
    cloud.points.emplace_back(s.table_center.x() + u(rng), s.table_center.y() + u(rng), z(rng));
    cloud.source.push_back(0);
  }
  const TableAnalysis a = AnalyzeTable(cloud, s.table_center);
  ASSERT_TRUE(a.ok);
  EXPECT_EQ(a.classification.kind, TableKind::kEmpty);
  EXPECT_TRUE(a.objects.empty());
}

TEST(TableTop, CenterRadiusHeightWithOffsetPrior) {
  for (double bearing : {0.0, 1.3, -2.2}) {
    for (double distance : {0.9, 1.2, 1.6}) {
      const Scene s = At({Standing(false, 2.05, 1.05, 0.1)});
      const MapCloud cloud = Look(s, {FacingPose(s.table_center, distance, bearing)}, {0.0});
      const TableTopEstimate t = EstimateTableTop(cloud.points, s.table_center + Eigen::Vector2d(-0.09, 0.08));
      ASSERT_TRUE(t.ok) << t.failure;
      EXPECT_LT((t.circle.center - s.table_center).norm(), 0.005) << bearing << " " << distance;
      EXPECT_NEAR(t.circle.radius, 0.40, 0.006);
      EXPECT_NEAR(t.top_height, 0.185, 0.002);
      EXPECT_GT(t.side_points, 100);
    }
  }
}

TEST(TableTop, NarrowViewFromTheEdgeUsesTheTopBoundary) {
  // At pi/8 from 0.6 m off the edge the side wall is below the view: only the top is seen,
  // and only pans to both sides cover the outline.
  const Scene s = At({});
  CameraOptions cam;
  cam.view_angle = M_PI / 8;
  const MapCloud cloud = Look(s, {FacingPose(s.table_center, 1.0, 0.7)}, {-0.35, 0.0, 0.35}, cam);
  const TableTopEstimate t = EstimateTableTop(cloud.points, s.table_center + Eigen::Vector2d(0.05, 0.05));
  ASSERT_TRUE(t.ok) << t.failure;
  std::printf("pi/8 top-only: centre error %.1f mm, radius %.4f, side %d edge %d\n",
              1e3 * (t.circle.center - s.table_center).norm(), t.circle.radius, t.side_points, t.edge_points);
  EXPECT_LT((t.circle.center - s.table_center).norm(), 0.02);
}

TEST(TableTop, FailsCleanlyWithoutATable) {
  Scene s = At({});
  s.has_table = false;
  const MapCloud cloud = Look(s, {FacingPose(s.table_center, 1.0, 0.0)}, {0.0});
  const TableTopEstimate t = EstimateTableTop(cloud.points, s.table_center);
  EXPECT_FALSE(t.ok);
  EXPECT_FALSE(t.failure.empty());
  const TableAnalysis a = AnalyzeTable(cloud, s.table_center);
  EXPECT_FALSE(a.ok);
}

TEST(Stitch, PansAndPosesLandInTheMapFrame) {
  const Scene s = At({Standing(false, 2.0, 1.0, 0.12)});
  const Eigen::Vector3d pose = FacingPose(s.table_center, 1.0, 0.5);
  // The same object from three pans and a second pose: its top points agree in the map.
  const MapCloud cloud = Look(s, {pose, FacingPose(s.table_center, 1.3, -0.4)}, {-0.3, 0.0, 0.3});
  ASSERT_EQ(cloud.viewpoints.size(), 6u);
  ASSERT_EQ(cloud.points.size(), cloud.source.size());
  int object_points = 0;
  for (const auto& p : cloud.points) {
    if (p.z() > 0.2 && p.z() < 0.31) {
      ++object_points;
      EXPECT_LT((p.head<2>() - s.table_center).norm(), 0.05) << p.transpose();
    }
  }
  EXPECT_GT(object_points, 200);
  // Viewpoints are the lens positions in the map frame.
  const Eigen::Vector3d lens = BaseToMap(pose, Eigen::Vector3d(-0.2 + 0.034 * std::cos(-0.3), 0.034 * std::sin(-0.3), 0.305));
  EXPECT_LT((cloud.viewpoints[0] - lens).norm(), 1e-6);
  // Round trip of the frame helpers.
  const Eigen::Vector3d p(0.4, -0.2, 0.3);
  EXPECT_LT((MapToBase(pose, BaseToMap(pose, p)) - p).norm(), 1e-12);
}

TEST(Stitch, FiltersRangeRobotAndVoxels) {
  PosedCloud pc;
  pc.cloud.sensor_origin = {-0.2, 0, 0.3};
  pc.cloud.points = {{0.1f, 0.0f, 0.1f},        // on the robot
                     {1.0f, -0.002f, 0.203f},   // kept
                     {1.004f, -0.006f, 0.205f}, // same 1 cm voxel in the map
                     {5.5f, 0.0f, 0.3f},     // beyond range
                     {std::nanf(""), 0.0f, 0.0f}};
  pc.robot_pose = {1.0, 2.0, M_PI / 2};
  const MapCloud a = StitchClouds(std::span<const PosedCloud>(&pc, 1));
  ASSERT_EQ(a.points.size(), 2u);
  EXPECT_NEAR(a.points[0].x(), 1.002, 1e-6);
  EXPECT_NEAR(a.points[0].y(), 3.0, 1e-6);
  StitchOptions o;
  o.voxel = 0.01;
  const MapCloud b = StitchClouds(std::span<const PosedCloud>(&pc, 1), o);
  EXPECT_EQ(b.points.size(), 1u);
}

TEST(ObjectEstimation, LyingObjectsAxisLengthAndShape) {
  int right_shape = 0, n = 0;
  for (bool cylinder : {false, true}) {
    for (double yaw : {0.0, 0.5, 1.2, -0.8}) {
      for (double bearing : {0.3, 2.0}) {
        const Scene s = At({Lying(cylinder, 2.02, 0.97, 0.1, yaw)});
        const MapCloud cloud = Look(s, {FacingPose(s.table_center, 1.0, bearing)}, {0.0});
        const TableAnalysis a = AnalyzeTable(cloud, s.table_center);
        ASSERT_TRUE(a.ok);
        ASSERT_EQ(a.objects.size(), 1u);
        const ObjectEstimate& e = a.objects[0];
        EXPECT_EQ(e.posture, ObjectPosture::kLying);
        EXPECT_NEAR(e.height, 0.05, 0.006);
        // Axis along yaw + pi/2; when seen along its axis the length is foreshortened.
        const double axis = yaw + M_PI / 2;
        const double along_view = std::abs(std::cos(axis - bearing));
        if (along_view < 0.8) {
          EXPECT_LT(AngleDiff(e.yaw, axis, M_PI), 0.15) << cylinder << " " << yaw << " " << bearing;
          EXPECT_NEAR(e.length, 0.1, 0.015);
          EXPECT_LT((e.center.head<2>() - Eigen::Vector2d(2.02, 0.97)).norm(), 0.012);
          ++n;
          right_shape += (e.shape == ObjectShape::kCylinder) == cylinder;
        }
        EXPECT_EQ(a.classification.kind, TableKind::kHard);
      }
    }
  }
  std::printf("lying objects: shape right %d/%d\n", right_shape, n);
  EXPECT_GE(right_shape, n * 3 / 4);
}

TEST(ObjectEstimation, TiltedObjectIsFlagged) {
  // A box held at 30 degrees (as if leaning on something not seen).
  SceneObject o = Standing(false, 2.0, 1.0, 0.1, 0.0);
  o.rotation = testing::Rpy(0, 0.52, 0.3);
  o.position.z() = 0.185 + 0.025 * std::sin(0.52) + 0.05 * std::cos(0.52);
  for (double bearing : {0.3, 1.9, -2.0}) {
    const Scene s = At({o});
    const MapCloud cloud = Look(s, {FacingPose(s.table_center, 1.0, bearing)}, {0.0});
    const TableAnalysis a = AnalyzeTable(cloud, s.table_center);
    ASSERT_TRUE(a.ok);
    ASSERT_GE(a.objects.size(), 1u);
    EXPECT_EQ(a.objects[0].posture, ObjectPosture::kTilted) << bearing;
    EXPECT_NEAR(a.objects[0].tilt, 0.52, 0.2) << bearing;
    EXPECT_EQ(a.classification.kind, TableKind::kHard);
  }
}

TEST(ObjectEstimation, StandingShapeYawCenterHeightUnderNoise) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-0.15, 0.15), yaw_u(-M_PI, M_PI), h_u(0.06, 0.12), b_u(-M_PI, M_PI);
  int right = 0, n = 0;
  double worst_center = 0, worst_height = 0, worst_yaw = 0;
  for (int k = 0; k < 40; ++k) {
    const bool cylinder = k % 2 == 1;
    const Eigen::Vector2d c(2.0 + u(rng), 1.0 + u(rng));
    const double yaw = yaw_u(rng), h = h_u(rng);
    const Scene s = At({Standing(cylinder, c.x(), c.y(), h, yaw)});
    CameraOptions cam;
    cam.noise = 0.003;
    cam.seed = static_cast<uint32_t>(k + 1);
    const MapCloud cloud = Look(s, {FacingPose(s.table_center, 1.0, b_u(rng))}, {0.0}, cam);
    const TableAnalysis a = AnalyzeTable(cloud, s.table_center);
    ASSERT_TRUE(a.ok);
    ASSERT_EQ(a.objects.size(), 1u) << k;
    const ObjectEstimate& e = a.objects[0];
    ++n;
    right += (e.shape == ObjectShape::kCylinder) == cylinder;
    worst_center = std::max(worst_center, (e.center.head<2>() - c).norm());
    worst_height = std::max(worst_height, std::abs(e.height - h));
    if (!cylinder) worst_yaw = std::max(worst_yaw, AngleDiff(e.yaw, yaw, M_PI / 2));
    EXPECT_EQ(e.posture, ObjectPosture::kStanding);
    EXPECT_EQ(a.classification.kind, TableKind::kEasy);
  }
  std::printf("standing, 3 mm noise, one view: shape %d/%d, worst centre %.1f mm, height %.1f mm, box yaw %.1f deg\n",
              right, n, 1e3 * worst_center, 1e3 * worst_height, worst_yaw * 180 / M_PI);
  EXPECT_GE(right, n * 9 / 10);
  EXPECT_LT(worst_center, 0.008);
  EXPECT_LT(worst_height, 0.008);
  EXPECT_LT(worst_yaw, 10 * M_PI / 180);
}

// An object mostly hidden behind a nearer one of about its height shows a sliver; the
// centres fitted to the sliver's lower and upper halves differ by noise, which must not be
// read as a lean (the upright model explains the sliver as well as a tilted one).
TEST(ObjectEstimation, PartlyHiddenObjectStaysStanding) {
  int cases = 0;
  for (double lateral : {0.025, 0.03, 0.035, 0.04, -0.03, -0.035}) {
    for (double h : {0.07, 0.09, 0.11}) {
      for (bool cylinder : {true, false}) {
        const Scene s = At({Standing(false, 2.15, 1.0, h + 0.003, 0.1), Standing(cylinder, 1.98, 1.0 + lateral, h, 0.4)});
        CameraOptions cam;
        cam.seed = 3;
        const MapCloud cloud = Look(s, {FacingPose(s.table_center, 1.0, 0.0)}, {0.0}, cam);
        const TableAnalysis a = AnalyzeTable(cloud, s.table_center);
        ASSERT_TRUE(a.ok);
        ++cases;
        EXPECT_EQ(a.objects.size(), 2u) << lateral << " " << h << " " << cylinder;
        for (const auto& e : a.objects) EXPECT_EQ(e.posture, ObjectPosture::kStanding) << lateral << " " << h;
        EXPECT_EQ(a.classification.kind, TableKind::kEasy) << lateral << " " << h << " " << a.classification.reason;
      }
    }
  }
  EXPECT_EQ(cases, 36);
}

TEST(ObjectEstimation, FootprintGapUsesModels) {
  ObjectEstimate a, b;
  a.shape = ObjectShape::kBox;
  a.center = {0, 0, 0.2};
  b.shape = ObjectShape::kCylinder;
  b.center = {0.1, 0, 0.2};
  EXPECT_NEAR(FootprintGap(a, b), 0.05, 1e-3);
  b.center = {0.05, 0, 0.2};
  EXPECT_NEAR(FootprintGap(a, b), 0.0, 1e-3);
  a.yaw = M_PI / 4;  // corner towards b: the boxes' outlines now overlap
  EXPECT_LT(FootprintGap(a, b), 0.0);
}

TEST(TableAnalysis, RuntimePerTable) {
  const SceneObject support = Standing(false, 2.0, 1.0, 0.11, 0.0);
  const Scene s = At({support, Standing(true, 2.052, 1.0, 0.08), Lying(false, 1.95, 1.06, 0.1, 0.0),
                      testing::Leaning(false, support, -M_PI / 2, 0.08, 0.6), Standing(false, 2.2, 0.8, 0.09)});
  const MapCloud cloud = Look(s, {FacingPose(s.table_center, 1.0, 0.2)}, {-0.3, 0.0, 0.3});
  const auto t0 = std::chrono::steady_clock::now();
  const TableAnalysis a = AnalyzeTable(cloud, s.table_center);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::printf("AnalyzeTable on %zu points (%zu above the top): %.1f ms\n", cloud.points.size(), a.object_points.size(), ms);
  ASSERT_TRUE(a.ok);
  EXPECT_EQ(a.classification.kind, TableKind::kHard);
}

TEST(Options, JsonDefaultsUnknownKeysAndTypes) {
  TableAnalysisOptions o;
  std::string error;
  ASSERT_TRUE(LoadOptions(nlohmann::json::parse(R"({"classify": {"touch_gap": 0.03}, "table": {"nominal_radius": 0.41}})"), &o, &error))
      << error;
  EXPECT_DOUBLE_EQ(o.classify.touch_gap, 0.03);
  EXPECT_DOUBLE_EQ(o.table.nominal_radius, 0.41);
  EXPECT_DOUBLE_EQ(o.table.nominal_height, 0.185);  // default kept
  EXPECT_FALSE(LoadOptions(nlohmann::json::parse(R"({"classify": {"touch_gapp": 0.03}})"), &o, &error));
  EXPECT_NE(error.find("classify.touch_gapp"), std::string::npos) << error;
  EXPECT_FALSE(LoadOptions(nlohmann::json::parse(R"({"min_above_top": "high"})"), &o, &error));
  EXPECT_FALSE(LoadOptions(nlohmann::json::parse("[1, 2]"), &o, &error));
  TableDetectorOptions d;
  ASSERT_TRUE(LoadOptions(OptionsToJson(TableDetectorOptions{}), &d, &error)) << error;
  EXPECT_EQ(OptionsToJson(d), OptionsToJson(TableDetectorOptions{}));
}

TEST(ObjectEstimation, TiltFromTopHeightInvertsTheTopOfATiltedObject) {
  for (double length : {0.06, 0.09, 0.12}) {
    for (double tilt : {0.0, 0.05, 0.17, 0.3}) {
      const double top = length * std::cos(tilt) + 0.05 * std::sin(tilt);
      EXPECT_NEAR(TiltFromTopHeight(length, top, 0.05), tilt, 1e-9) << length;
    }
    EXPECT_EQ(TiltFromTopHeight(length, length - 0.004, 0.05), 0.0);  // below the upright top
    EXPECT_NEAR(TiltFromTopHeight(length, 1.0, 0.05), std::atan2(0.05, length), 1e-12);  // above any top
  }
  EXPECT_EQ(TiltFromTopHeight(0.0, 0.1, 0.05), 0.0);
}

// An object set down at the target table's rim, tilted 13 deg, seen from the side-on dock
// (one pi/4 and four pi/8 pans of the 64 x 64 sensor): from one side its footprint and
// section look upright, but its top stands 8..10 mm above the height measured when it was
// picked.
TEST(ObjectEstimation, SlightTiltSeenFromTheDockIsToldByTheTop) {
  const Eigen::Vector2d c(2.0, 1.0);
  const double bearing = 0.7;
  const Eigen::Vector2d out(std::cos(bearing), std::sin(bearing));
  const Eigen::Vector2d spot = c + 0.32 * out;
  const Eigen::Vector2d base = c + 0.6 * out;
  const Eigen::Vector3d dock(base.x(), base.y(), bearing + M_PI / 2);
  const Eigen::Vector2d casing = base + Eigen::Rotation2Dd(dock.z()) * Eigen::Vector2d(-0.2, 0);
  const double pan = std::remainder(std::atan2((c - casing).y(), (c - casing).x()) - dock.z(), 2 * M_PI);
  CameraOptions sensor;
  sensor.pixels = 64;  // the simulated sensor's rays per side
  const auto from_dock = [&](const SceneObject& o) {
    const Scene s = At({o}, c);
    std::vector<PosedCloud> clouds;
    clouds.push_back({RenderDepth(s, dock, pan, sensor), dock});
    for (double dp : {-0.42, -0.14, 0.14, 0.42}) {
      CameraOptions detail = sensor;
      detail.view_angle = M_PI / 8;
      detail.seed = 7 + static_cast<uint32_t>(clouds.size());
      clouds.push_back({RenderDepth(s, dock, pan + dp, detail), dock});
    }
    return AnalyzeTable(StitchClouds(clouds), c);
  };
  const ObjectModelOptions model;
  int upright_looking = 0;
  for (double h : {0.06, 0.12}) {
    for (int k = 0; k < 4; ++k) {
      const bool cylinder = k % 2 == 1;
      const SceneObject upright = Standing(cylinder, spot.x(), spot.y(), h, 0.2);
      // The height measured at the pick: an upright view from a metre away.
      const Scene source = At({upright}, c);
      const TableAnalysis picked = AnalyzeTable(Look(source, {FacingPose(c, 1.0, bearing)}, {0.0}, sensor), c);
      ASSERT_EQ(picked.objects.size(), 1u);
      const double length = picked.objects[0].length;

      const PlacedObject straight = FindPlacedObject(from_dock(upright).objects, spot, 0.04, length, model);
      EXPECT_TRUE(straight.seen);
      EXPECT_TRUE(straight.standing) << h << " " << k << ": top " << straight.top << ", picked " << length;

      const double tilt = 0.23, lean = k * M_PI / 2;
      SceneObject tilted = upright;
      tilted.rotation = Eigen::AngleAxisd(tilt, Eigen::Vector3d(-std::sin(lean), std::cos(lean), 0)).toRotationMatrix() *
                        upright.rotation;
      tilted.position.z() = testing::kTableHeight + 0.025 * std::sin(tilt) + h / 2 * std::cos(tilt);
      tilted.position.head<2>() += (h / 2 * std::sin(tilt) - 0.025 * (1 - std::cos(tilt))) *
                                   Eigen::Vector2d(std::cos(lean), std::sin(lean));
      const TableAnalysis seen = from_dock(tilted);
      const bool upright_posture = std::any_of(seen.objects.begin(), seen.objects.end(), [](const ObjectEstimate& e) {
        return e.posture == ObjectPosture::kStanding;
      });
      upright_looking += upright_posture;
      const PlacedObject placed = FindPlacedObject(seen.objects, spot, 0.04, length, model);
      EXPECT_TRUE(placed.seen);
      EXPECT_FALSE(placed.standing) << h << " " << k << ": top " << placed.top << ", picked " << length;
      EXPECT_NEAR(placed.tilt, tilt, 0.1) << h << " " << k;
    }
  }
  std::printf("tilted 13 deg, read upright by some estimate's posture: %d of 8\n", upright_looking);
  EXPECT_GT(upright_looking, 0);  // the case the top check is there for
}

}  // namespace
}  // namespace youbot::autonomy::perception
