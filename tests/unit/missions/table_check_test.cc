// The transfer behaviour's table checks (server/autonomy/missions/table_check.h) on
// synthetic depth scans taken the way the behaviour scans at a dock (one pi/4 view at the
// table centre, four pi/8 views panned about it), from the dock of a table estimate that is
// 0.21 m off the real table (generated house 1 in mode NONE: the identified target table
// was 0.21 m off in the SLAM map and an object was released beside it).
#include "server/autonomy/missions/table_check.h"

#include <cmath>
#include <cstdio>
#include <numbers>

#include <gtest/gtest.h>

#include "server/autonomy/manipulation/grasp_planner.h"
#include "server/autonomy/missions/transfer_objects_behavior.h"
#include "tests/unit/perception/synthetic_depth.h"

namespace youbot::autonomy::missions {
namespace {

namespace pt = perception::testing;

// The behaviour's scan at the side-on dock of `believed` at `bearing`. A dock that would
// put the base into the real table ends where the docking safety layer stops it, at the
// real table's dock.
perception::MapCloud ScanAtDock(const pt::Scene& scene, const manipulation::TableEstimate& believed, double bearing,
                                Eigen::Vector3d* dock_out = nullptr) {
  const TransferObjectsOptions o;
  const manipulation::ArmGeometry arm;
  Eigen::Vector3d dock = manipulation::DockPose(believed, bearing, arm, o.dock);
  const manipulation::TableEstimate real{scene.table_center, scene.table_radius, scene.table_height};
  const Eigen::Vector3d real_dock = manipulation::DockPose(real, bearing, arm, o.dock);
  if ((dock.head<2>() - real.center).norm() < (real_dock.head<2>() - real.center).norm()) dock = real_dock;
  if (dock_out) *dock_out = dock;
  const Eigen::Vector3d c = manipulation::MapToBase(dock, {believed.center.x(), believed.center.y(), 0.0});
  const double base_pan = std::atan2(c.y(), c.x() - o.casing_x);
  std::vector<perception::PosedCloud> clouds;
  pt::CameraOptions cam;
  cam.pixels = 64;  // the simulator's depth resolution
  cam.view_angle = o.wide_view;
  clouds.push_back({pt::RenderDepth(scene, dock, base_pan, cam), dock});
  for (double pan : o.detail_pans) {
    cam.view_angle = o.detail_view;
    ++cam.seed;
    clouds.push_back({pt::RenderDepth(scene, dock, base_pan + pan, cam), dock});
  }
  return perception::StitchClouds(clouds, o.stitch);
}

pt::Scene TableAt(const Eigen::Vector2d& c) {
  pt::Scene s;
  s.table_center = c;
  return s;
}

Eigen::Vector2d Unit(double a) { return {std::cos(a), std::sin(a)}; }

// The spot the behaviour would pick first: the free placement candidate nearest the arm.
Eigen::Vector2d FirstSpot(const manipulation::TableEstimate& t, const Eigen::Vector3d& dock) {
  const TransferObjectsOptions o;
  const manipulation::ArmGeometry arm;
  const Eigen::Vector2d j1 = manipulation::BaseToMap(dock, {arm.j1[0], 0, 0}).head<2>();
  return *manipulation::ChoosePlacementSpot(t, {}, j1, o.placement);
}

struct Case {
  const char* name;
  double bearing;  // of the dock on the believed table
  double offset;   // rad, direction of the estimate's error relative to the bearing
};

TEST(TableCheckTest, RefitFindsTheRealTableWhenTheEstimateIsOffByTwentyCentimetres) {
  const Eigen::Vector2d real(1.5, 2.0);
  const TransferObjectsOptions o;
  const TableCheckOptions& tc = o.table_check;
  for (const Case& k : {Case{"towards the dock", 0.3, 0.0}, Case{"away from it", 0.3, std::numbers::pi},
                        Case{"sideways", 2.0, std::numbers::pi / 2}, Case{"diagonal", -1.2, 0.8}}) {
    const manipulation::TableEstimate believed{real + 0.21 * Unit(k.bearing + k.offset), 0.4, 0.185};
    Eigen::Vector3d dock;
    const perception::MapCloud cloud = ScanAtDock(TableAt(real), believed, k.bearing, &dock);
    // Before: AnalyzeTable from the believed centre alone (its table-top fit searches 0.15 m).
    const perception::TableAnalysis before = perception::AnalyzeTable(cloud, believed.center, o.analysis);
    const TableRefit r = RefitTable(cloud, believed.center, o.analysis, tc);
    ASSERT_TRUE(r.analysis.ok) << k.name << ": " << r.analysis.failure;
    const double error = (r.analysis.table.circle.center - real).norm();
    std::printf("%-16s AnalyzeTable alone: %s, %.3f m off, %d contradicting points; refit %.3f m off, %d points\n",
                k.name, before.ok ? "ok" : before.failure.c_str(),
                before.ok ? (before.table.circle.center - real).norm() : 0.0, r.first_contradictions, error,
                r.contradictions);
    EXPECT_LT(error, 0.02) << k.name;
    EXPECT_LE(r.contradictions, tc.max_contradictions) << k.name;
    if (before.ok) {
      // The first spot on AnalyzeTable's circle is refused: that circle is contradicted.
      manipulation::TableEstimate old = believed;
      old.center = before.table.circle.center;
      const Eigen::Vector2d spot = FirstSpot(old, dock);
      const bool consistent = TableContradictions(cloud, old.center, 0.4, before.table.top_height, tc) <=
                              tc.max_contradictions;
      const SpotCheck c = CheckSpot(cloud, spot, before.table.top_height, consistent, tc);
      EXPECT_FALSE(consistent) << k.name;
      if ((spot - real).norm() > 0.4) {
        EXPECT_FALSE(c.ok) << k.name;
      }
    }
    // The base re-docks on the refitted circle and scans again (the realignment); the spot
    // chosen there is on the real table, 8 cm in from its rim, and the check passes.
    manipulation::TableEstimate refit = believed;
    refit.center = r.analysis.table.circle.center;
    Eigen::Vector3d dock2;
    const perception::MapCloud cloud2 = ScanAtDock(TableAt(real), refit, k.bearing, &dock2);
    const TableRefit r2 = RefitTable(cloud2, refit.center, o.analysis, tc);
    ASSERT_TRUE(r2.analysis.ok);
    EXPECT_FALSE(r2.searched) << k.name;
    EXPECT_LT((r2.analysis.table.circle.center - real).norm(), 0.01) << k.name;
    refit.center = r2.analysis.table.circle.center;
    const Eigen::Vector2d spot = FirstSpot(refit, dock2);
    EXPECT_LT((spot - real).norm(), 0.4 - 0.07) << k.name;
    const SpotCheck check = CheckSpot(cloud2, spot, r2.analysis.table.top_height, true, tc);
    EXPECT_TRUE(check.ok) << k.name << ": " << check.reason;
  }
}

TEST(TableCheckTest, ARightEstimateIsKeptAsAnalyzeTableFitsIt) {
  const Eigen::Vector2d real(1.5, 2.0);
  const TransferObjectsOptions o;
  for (double bearing : {0.3, 2.0, -1.2}) {
    const manipulation::TableEstimate believed{real + Eigen::Vector2d(0.02, -0.015), 0.4, 0.185};
    const perception::MapCloud cloud = ScanAtDock(TableAt(real), believed, bearing);
    const perception::TableAnalysis a = perception::AnalyzeTable(cloud, believed.center, o.analysis);
    const TableRefit r = RefitTable(cloud, believed.center, o.analysis, o.table_check);
    ASSERT_TRUE(r.analysis.ok);
    EXPECT_FALSE(r.searched) << bearing << ": " << r.first_contradictions << " contradicting points";
    EXPECT_NEAR((r.analysis.table.circle.center - a.table.circle.center).norm(), 0.0, 1e-9);
    EXPECT_LT((r.analysis.table.circle.center - real).norm(), 0.01);
  }
}

TEST(TableCheckTest, ASpotBesideTheTableOrNearItsRimIsRefused) {
  // Seen from the dock of an estimate 0.21 m off (the base 0.83 m from the real centre).
  // Where house 1 released the object (0.496 m from the real centre, 0.33 m beside the base)
  // the camera sees neither table nor floor: only the contradicted circle refuses it. A spot
  // the camera covers is refused when it sees the floor there, or (on an untrusted circle)
  // no table top on one side; the spots 8 cm in from the rim and further in that it covers pass, also without a
  // trusted circle.
  const Eigen::Vector2d real(1.5, 2.0);
  const TableCheckOptions tc;
  const double bearing = 0.3;
  const manipulation::TableEstimate believed{real + 0.21 * Unit(bearing), 0.4, 0.185};
  const perception::MapCloud cloud = ScanAtDock(TableAt(real), believed, bearing);
  const bool consistent = TableContradictions(cloud, believed.center, 0.4, 0.185, tc) <= tc.max_contradictions;
  EXPECT_FALSE(consistent);
  const Eigen::Vector2d released = real + 0.496 * Unit(bearing);
  const SpotCheck beside = CheckSpot(cloud, released, 0.185, consistent, tc);
  std::printf("the spot house 1 released at: %s\n", beside.ok ? "accepted" : beside.reason.c_str());
  EXPECT_FALSE(beside.ok);
  EXPECT_FALSE(beside.seen);
  // Beside the table, 1.2 rad round, where the camera sees the floor: refused even on a
  // trusted circle (from this dock the floor within 0.7 m of the camera and behind the
  // table is out of view, so this case is rare; the circle check above does the work).
  const SpotCheck far = CheckSpot(cloud, real + 0.47 * Unit(bearing + 1.2), 0.185, true, tc);
  EXPECT_FALSE(far.ok) << far.low_points << " low points";
  EXPECT_GT(far.low_points, tc.spot_max_low);
  EXPECT_FALSE(CheckSpot(cloud, real + 0.40 * Unit(bearing + 0.3), 0.185, false, tc).ok);
  for (double db : {-0.3, 0.0, 0.3}) {
    EXPECT_TRUE(CheckSpot(cloud, real + 0.22 * Unit(bearing + db), 0.185, false, tc).ok) << db;
  }
  EXPECT_TRUE(CheckSpot(cloud, real + 0.32 * Unit(bearing - 0.3), 0.185, false, tc).ok);
}

}  // namespace
}  // namespace youbot::autonomy::missions
