// Closed-loop docking geometry: the dock bearing of a base pose, the error against a dock
// pose recomputed from a refitted table circle, orbit targets along the dock circle and the
// proportional command that converges on a dock pose.
#include "server/autonomy/manipulation/table_docking.h"

#include <cmath>

#include <gtest/gtest.h>

namespace youbot::autonomy::manipulation {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(TableDockingTest, DockBearingOfInvertsDockPose) {
  const TableEstimate table{{1.5, -2.0}, 0.4, 0.185};
  for (double b = -3.0; b <= 3.0; b += 0.37) {
    const Eigen::Vector3d pose = DockPose(table, b);
    EXPECT_NEAR(WrapAngle(DockBearingOf(table, pose) - b), 0.0, 1e-9) << b;
    EXPECT_NEAR(DockError(pose, DockPose(table, b)).distance, 0.0, 1e-12);
  }
}

TEST(TableDockingTest, RefittedCircleGivesTheCorrection) {
  // The mapped centre is 3 cm off; the base docked against it. The dock pose recomputed from
  // the refitted circle differs from the base pose by exactly that offset.
  const TableEstimate mapped{{0.0, 0.0}, 0.4, 0.185};
  const TableEstimate refit{{0.03, 0.0}, 0.4, 0.185};
  const double bearing = kPi / 2;
  const Eigen::Vector3d pose = DockPose(mapped, bearing);
  const DockErrorValue e = DockError(pose, DockPose(refit, bearing));
  EXPECT_NEAR(e.distance, 0.03, 1e-9);
  EXPECT_NEAR(e.yaw, 0.0, 1e-12);
  EXPECT_FALSE(e.within(DockControlOptions{}));
}

TEST(TableDockingTest, OrbitTargetStepsAlongTheDockCircle) {
  const TableEstimate table{{0.0, 0.0}, 0.4, 0.185};
  const DockControlOptions control;
  const DockOptions dock;
  const Eigen::Vector3d pose = DockPose(table, 0.0);
  const Eigen::Vector3d far = OrbitTarget(table, pose, 1.0, control);
  EXPECT_NEAR(DockBearingOf(table, far), control.orbit_step, 1e-9);
  const Eigen::Vector2d j1 = BaseToMap(far, {ArmGeometry{}.j1[0], 0, 0}).head<2>();
  EXPECT_NEAR((j1 - table.center).norm(), dock.standoff, 1e-9);
  const Eigen::Vector3d back = OrbitTarget(table, pose, -1.0, control);
  EXPECT_NEAR(DockBearingOf(table, back), -control.orbit_step, 1e-9);
  const Eigen::Vector3d near = OrbitTarget(table, pose, 0.05, control);
  EXPECT_NEAR(DockError(near, DockPose(table, 0.05)).distance, 0.0, 1e-9);
}

TEST(TableDockingTest, DockVelocityConvergesFromAnOffset) {
  // Integrate the command as an ideal holonomic base would move.
  const TableEstimate table{{0.0, 0.0}, 0.4, 0.185};
  const DockControlOptions control;
  const Eigen::Vector3d goal = DockPose(table, 0.7);
  Eigen::Vector3d pose = goal + Eigen::Vector3d(0.25, -0.3, 0.4);
  const double dt = 0.05;
  int ticks = 0;
  for (; ticks < 600 && !DockError(pose, goal).within(control); ++ticks) {
    const BaseVelocity v = DockVelocity(pose, goal, control);
    EXPECT_LE(std::hypot(v.forward, v.lateral), control.max_speed + 1e-9);
    EXPECT_LE(std::abs(v.yaw_rate), control.max_yaw_rate + 1e-9);
    const double c = std::cos(pose.z()), s = std::sin(pose.z());
    pose.x() += dt * (c * v.forward - s * v.lateral);
    pose.y() += dt * (s * v.forward + c * v.lateral);
    pose.z() = WrapAngle(pose.z() + dt * v.yaw_rate);
  }
  EXPECT_TRUE(DockError(pose, goal).within(control)) << DockError(pose, goal).distance;
  EXPECT_LT(ticks, 600);
}

TEST(TableDockingTest, StagingPoseIsRadiallyOutside) {
  const TableEstimate table{{2.0, 1.0}, 0.4, 0.185};
  const double bearing = -2.2;
  const Eigen::Vector3d dock = DockPose(table, bearing);
  const Eigen::Vector3d staging = StagingPose(table, bearing, 0.35);
  EXPECT_NEAR(staging.z(), dock.z(), 1e-12);
  EXPECT_NEAR(DockBearingOf(table, staging), bearing, 1e-9);
  const Eigen::Vector2d d = staging.head<2>() - dock.head<2>();
  EXPECT_NEAR(d.norm(), 0.35, 1e-9);
  EXPECT_NEAR(d.normalized().dot(Eigen::Vector2d(std::cos(bearing), std::sin(bearing))), 1.0, 1e-9);
}

TEST(TableDockingTest, AroundTableKeepsTheTurningBaseOffTheTable) {
  const TableEstimate table{{1.0, 2.0}, 0.4, 0.185};
  const Eigen::Vector3d from = DockPose(table, 0.3);
  // Front-on, facing the centre from bearing -1.2.
  const double b = -1.2;
  const Eigen::Vector3d to(table.center.x() + 0.715 * std::cos(b), table.center.y() + 0.715 * std::sin(b),
                           WrapAngle(b + kPi));
  const double radius = 1.0;
  const auto w = AroundTable(table, from, to, radius, 0.3);
  ASSERT_GE(w.size(), 3u);
  EXPECT_NEAR(DockError(w.back(), to).distance, 0.0, 1e-12);
  EXPECT_NEAR(w.front().z(), from.z(), 1e-12);
  EXPECT_NEAR(w[w.size() - 2].z(), to.z(), 1e-9);
  // A turning base (half diagonal 0.337 m) at every circle waypoint clears the rim; the
  // bearing changes by at most the step between them.
  for (size_t i = 0; i + 1 < w.size(); ++i) {
    EXPECT_NEAR((w[i].head<2>() - table.center).norm(), radius, 1e-9);
    EXPECT_GT(radius - 0.337, table.radius);
    if (i > 0) {
      const Eigen::Vector2d p = w[i - 1].head<2>() - table.center, q = w[i].head<2>() - table.center;
      EXPECT_LE(std::abs(WrapAngle(std::atan2(q.y(), q.x()) - std::atan2(p.y(), p.x()))), 0.3 + 1e-9);
    }
  }
}

}  // namespace
}  // namespace youbot::autonomy::manipulation
