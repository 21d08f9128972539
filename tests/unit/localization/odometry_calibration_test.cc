// Calibrates the mecanum odometry against the MuJoCo sim: the youBot drives straight,
// sideways and turns on the spot in an empty scene with the default wheel slip, and the
// encoder odometry is compared with the true pose. Prints the error per metre and per
// radian (documented in server/autonomy/localization/README.md).
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include <gtest/gtest.h>

#include "server/autonomy/localization/mecanum_odometry.h"
#include "server/autonomy/localization/pose_2d.h"
#include "sim/scenario/scenario.h"
#include "sim/world/world.h"

namespace youbot::autonomy::localization {
namespace {

struct Drive {
  double translation_error = 0.0;  // m, odometry vs truth, in the start frame
  double rotation_error = 0.0;     // rad
  double distance = 0.0;           // m, true
  double turned = 0.0;             // rad, true (accumulated)
};

Drive DriveInSim(const BaseVelocity& velocity, double seconds) {
  // An open floor: one far wall and the three tables far away.
  sim::Scenario scenario;
  sim::Wall wall;
  wall.start = Eigen::Vector2d(-20.0, 20.0);
  wall.end = Eigen::Vector2d(20.0, 20.0);
  scenario.walls.push_back(wall);
  const sim::TableKind kinds[3] = {sim::TableKind::kEmpty, sim::TableKind::kEasy, sim::TableKind::kHard};
  for (int i = 0; i < 3; ++i) {
    sim::Table table;
    table.name = "table" + std::to_string(i);
    table.kind = kinds[i];
    table.center = Eigen::Vector2d(-6.0 + 6.0 * i, 15.0);
    scenario.tables.push_back(table);
  }
  scenario.robot_start = Eigen::Vector3d(0.0, 0.0, 0.3);
  std::string error;
  auto world = sim::World::Create(scenario, &error);
  EXPECT_TRUE(world) << error;
  if (!world) return {};
  MecanumOdometry odometry;
  odometry.Update(world->ReadSensors().wheels);
  const Eigen::Vector3d start = world->Truth().robot_pose;
  Eigen::Vector3d last = start;
  Drive d;
  CommandFrame command;
  command.base = velocity;
  world->Apply(command);
  const int ticks = static_cast<int>(seconds / sim::World::kControlPeriod);
  for (int t = 0; t < ticks; ++t) {
    for (int i = 0; i < sim::World::kStepsPerTick; ++i) world->Step();
    odometry.Update(world->ReadSensors().wheels);
    const Eigen::Vector3d now = world->Truth().robot_pose;
    d.distance += (now - last).head<2>().norm();
    d.turned += std::abs(NormalizeAngle(now.z() - last.z()));
    last = now;
  }
  const Eigen::Vector3d truth = Between(start, last);
  const Eigen::Vector3d& odom = odometry.pose();
  d.translation_error = (odom.head<2>() - truth.head<2>()).norm();
  d.rotation_error = std::abs(NormalizeAngle(odom.z() - truth.z()));
  return d;
}

TEST(OdometryCalibration, ErrorPerMetreAndPerRadianAgainstTheSim) {
  const Drive forward = DriveInSim({0.3, 0.0, 0.0}, 8.0);
  const Drive sideways = DriveInSim({0.0, 0.25, 0.0}, 8.0);
  const Drive turn = DriveInSim({0.0, 0.0, 0.8}, 8.0);
  std::printf("forward: %.3f m true, error %.4f m (%.2f %%), heading %.3f deg\n", forward.distance,
              forward.translation_error, 100.0 * forward.translation_error / forward.distance,
              forward.rotation_error * 180.0 / std::numbers::pi);
  std::printf("sideways: %.3f m true, error %.4f m (%.2f %%), heading %.3f deg\n", sideways.distance,
              sideways.translation_error, 100.0 * sideways.translation_error / sideways.distance,
              sideways.rotation_error * 180.0 / std::numbers::pi);
  std::printf("turn: %.3f rad true, error %.4f rad (%.2f %%), drift %.4f m\n", turn.turned, turn.rotation_error,
              100.0 * turn.rotation_error / turn.turned, turn.translation_error);
  ASSERT_GT(forward.distance, 1.5);
  ASSERT_GT(sideways.distance, 1.0);
  ASSERT_GT(turn.turned, 4.0);
  // The kinematics match the model: errors of a few percent, not a wrong sign or scale.
  EXPECT_LT(forward.translation_error / forward.distance, 0.05);
  EXPECT_LT(sideways.translation_error / sideways.distance, 0.10);
  EXPECT_LT(turn.rotation_error / turn.turned, 0.05);
}

}  // namespace
}  // namespace youbot::autonomy::localization
