// World: creation, lidar, encoders, GPS modes, depth, contacts, divergence, sleeping.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include "sim/scenario/generator.h"
#include "sim/sim_robot_io.h"
#include "sim/world/world.h"

namespace youbot::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

Scenario DefaultHouse() {
  const ScenarioResult r = LoadScenarioFile(DefaultScenarioPath());
  EXPECT_TRUE(r.scenario) << r.error;
  return r.scenario.value_or(Scenario{});
}

// A square room of half-size `half` with the tables far outside, the robot at the origin.
Scenario Room(double half, double yaw = 0.0) {
  Scenario s;
  s.name = "room";
  s.walls = {Wall{{-half - 0.05, -half}, {half + 0.05, -half}}, Wall{{-half - 0.05, half}, {half + 0.05, half}},
             Wall{{-half, -half}, {-half, half}}, Wall{{half, -half}, {half, half}}};
  s.tables = {Table{"t_empty", {50, 50}, TableKind::kEmpty}, Table{"t_easy", {50, -50}, TableKind::kEasy},
              Table{"t_hard", {-50, 50}, TableKind::kHard}};
  s.robot_start = Eigen::Vector3d(0, 0, yaw);
  s.noise = Noise{0.0, 0.0, 0.0, 3};
  return s;
}

std::unique_ptr<World> Make(const Scenario& s) {
  std::string error;
  auto w = World::Create(s, &error);
  EXPECT_TRUE(w) << error;
  return w;
}

void StepFor(World& w, double seconds) {
  const int n = static_cast<int>(std::lround(seconds / World::kPhysicsStep));
  for (int i = 0; i < n; ++i) w.Step();
}

TEST(WorldTest, CreatesDefaultHouse) {
  auto w = Make(DefaultHouse());
  ASSERT_TRUE(w);
  EXPECT_DOUBLE_EQ(w->time(), 0.0);
  const GroundTruth t = w->Truth();
  EXPECT_NEAR(t.robot_pose.x(), -5.5, 1e-9);
  EXPECT_NEAR(t.robot_pose.y(), 0.0, 1e-9);
  EXPECT_EQ(t.objects.size(), 10u);
  const SceneDescription scene = w->Scene();
  EXPECT_FALSE(scene.geoms.empty());
  EXPECT_EQ(w->Poses().positions.size(), scene.body_names.size());
  StepFor(*w, 0.1);
  EXPECT_NEAR(w->time(), 0.1, 1e-9);
  EXPECT_FALSE(w->diverged()) << w->divergence_reason();
}

TEST(WorldTest, CreatesGeneratedHouses) {
  for (uint32_t seed : {1u, 7u, 23u}) {
    const Scenario s = GenerateHouse(seed);
    auto w = Make(s);
    ASSERT_TRUE(w) << seed;
    const GroundTruth t = w->Truth();
    EXPECT_NEAR(t.robot_pose.x(), s.robot_start.x(), 1e-9);
    EXPECT_NEAR(t.robot_pose.y(), s.robot_start.y(), 1e-9);
    EXPECT_NEAR(std::remainder(t.robot_pose.z() - s.robot_start.z(), 2 * kPi), 0.0, 1e-9);
  }
}

TEST(WorldTest, RejectsInvalidScenario) {
  Scenario s = Room(3);
  s.tables.pop_back();
  std::string error;
  EXPECT_FALSE(World::Create(s, &error));
  EXPECT_NE(error.find("tables"), std::string::npos) << error;
  s = Room(3);
  s.walls[0].thickness = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(World::Create(s, &error));
  EXPECT_NE(error.find("walls[0].thickness"), std::string::npos) << error;
}

TEST(WorldTest, ObjectsSettleOnTheirTables) {
  for (uint32_t seed : {0u, 3u, 11u}) {
    for (const Scenario& s : {DefaultHouse(), GenerateHouse(seed)}) {
      auto w = Make(s);
      ASSERT_TRUE(w);
      w->set_object_sleeping(false);
      StepFor(*w, 3.0);
      ASSERT_FALSE(w->diverged()) << w->divergence_reason();
      const GroundTruth t = w->Truth();
      for (size_t i = 0; i < t.objects.size(); ++i) {
        EXPECT_EQ(t.objects[i].on_table, s.objects[i].table) << s.name << " " << t.objects[i].name;
        EXPECT_FALSE(t.objects[i].on_floor) << s.name << " " << t.objects[i].name;
        EXPECT_LT((t.objects[i].position - s.objects[i].position).norm(), 0.02) << s.name << " " << t.objects[i].name;
      }
    }
  }
}

TEST(WorldTest, LidarReadsWallAtKnownDistance) {
  auto w = Make(Room(2.0));
  ASSERT_TRUE(w);
  const autonomy::SensorFrame f = w->ReadSensors();
  ASSERT_TRUE(f.scan);
  const autonomy::LidarScan& scan = *f.scan;
  ASSERT_EQ(scan.ranges.size(), 684u);
  EXPECT_NEAR(scan.angle_min, -World::kLidarFov / 2, 1e-12);
  EXPECT_NEAR(scan.angle_min + 683 * scan.angle_increment, World::kLidarFov / 2, 1e-9);
  EXPECT_DOUBLE_EQ(scan.range_max, 5.0);
  const double mount_x = scan.mount.x();
  EXPECT_GT(mount_x, 0.1);
  // The inner face of the front wall is at x = 1.95; the ray straight ahead is index 341.5.
  const double ahead = 0.5 * (scan.ranges[341] + scan.ranges[342]);
  EXPECT_NEAR(ahead, 1.95 - mount_x, 1e-3);
  // Every ray hits the box room at the analytic distance (no self hits).
  for (size_t i = 0; i < scan.ranges.size(); ++i) {
    const double a = scan.angle_min + static_cast<double>(i) * scan.angle_increment + scan.mount.z();
    const Eigen::Vector2d o(mount_x, scan.mount.y()), d(std::cos(a), std::sin(a));
    double expected = 1e9;
    for (int axis = 0; axis < 2; ++axis) {
      if (std::abs(d[axis]) < 1e-12) continue;
      const double face = d[axis] > 0 ? 1.95 : -1.95;
      expected = std::min(expected, (face - o[axis]) / d[axis]);
    }
    ASSERT_NEAR(scan.ranges[i], std::min(expected, 5.0), 1e-4) << "ray " << i;
  }
}

TEST(WorldTest, LidarSeesNothingInOpenSpace) {
  auto w = Make(Room(20.0));
  ASSERT_TRUE(w);
  const autonomy::LidarScan scan = w->ScanLidar();
  for (float r : scan.ranges) ASSERT_FLOAT_EQ(r, 5.0f);
}

TEST(WorldTest, LidarMatchesMjRay) {
  Scenario s = DefaultHouse();
  s.noise.lidar_range_stddev = 0.0;
  s.robot_start = Eigen::Vector3d(-5.4, 3.2, 0.7);  // facing the hard table in the bedroom
  auto w = Make(s);
  ASSERT_TRUE(w);
  const autonomy::LidarScan scan = w->ScanLidar();
  const mjModel* m = w->model();
  const mjData* d = w->data();
  const int site = mj_name2id(m, mjOBJ_SITE, "lidar");
  mjtByte groups[mjNGROUP] = {1, 0, 1, 1, 1, 1};
  int hits = 0;
  for (size_t i = 0; i < scan.ranges.size(); ++i) {
    const double a = scan.angle_min + static_cast<double>(i) * scan.angle_increment;
    const mjtNum* R = d->site_xmat + 9 * site;
    const mjtNum local[3] = {std::cos(a), std::sin(a), 0};
    mjtNum dir[3];
    mju_mulMatVec(dir, R, local, 3, 3);
    int geom = -1;
    double x = mj_ray(m, d, d->site_xpos + 3 * site, dir, groups, 1, -1, &geom);
    if (x < 0 || x > 5.0) x = 5.0;
    hits += x < 5.0;
    ASSERT_NEAR(scan.ranges[i], x, 1e-5) << "ray " << i;
    if (geom >= 0) {
      ASSERT_NE(m->geom_group[geom], 1);
    }
  }
  EXPECT_GT(hits, 300);
}

TEST(WorldTest, LidarNoiseHasTheConfiguredSpread) {
  Scenario s = Room(2.0);
  s.noise.lidar_range_stddev = 0.01;
  auto w = Make(s);
  ASSERT_TRUE(w);
  const autonomy::LidarScan a = w->ScanLidar();
  const autonomy::LidarScan b = w->ScanLidar();
  double sum = 0;
  for (size_t i = 0; i < a.ranges.size(); ++i) sum += std::pow(a.ranges[i] - b.ranges[i], 2);
  const double stddev = std::sqrt(sum / static_cast<double>(a.ranges.size()) / 2);
  EXPECT_NEAR(stddev, 0.01, 0.002);
}

// Integrates the documented forward kinematics over encoder increments.
Eigen::Vector3d Odometry(const Eigen::Vector3d& start, const std::array<double, 4>& prev,
                         const std::array<double, 4>& now, Eigen::Vector3d pose = Eigen::Vector3d::Constant(1e9)) {
  if (pose.x() == 1e9) pose = start;
  const double r = World::kWheelRadius, l = World::kWheelLx + World::kWheelLy;
  const double fl = now[0] - prev[0], fr = now[1] - prev[1], rl = now[2] - prev[2], rr = now[3] - prev[3];
  const double dx = r / 4 * (fl + fr + rl + rr), dy = r / 4 * (-fl + fr + rl - rr);
  const double dth = r / (4 * l) * (-fl + fr - rl + rr);
  const double mid = pose.z() + dth / 2;
  pose.x() += std::cos(mid) * dx - std::sin(mid) * dy;
  pose.y() += std::sin(mid) * dx + std::cos(mid) * dy;
  pose.z() += dth;
  return pose;
}

struct Motion {
  double forward, lateral, yaw_rate;
};

class EncoderTest : public ::testing::TestWithParam<Motion> {};

TEST_P(EncoderTest, ForwardKinematicsMatchMotion) {
  auto w = Make(Room(6.0, 0.4));
  ASSERT_TRUE(w);
  SimRobotIO io(*w);
  autonomy::CommandFrame c;
  c.base = {GetParam().forward, GetParam().lateral, GetParam().yaw_rate};
  io.Command(c);
  Eigen::Vector3d pose = w->Truth().robot_pose;
  std::array<double, 4> prev = io.Tick().wheels.angles;
  for (int tick = 0; tick < 60; ++tick) {
    io.StepControlPeriod();
    const std::array<double, 4> now = io.Tick().wheels.angles;
    pose = Odometry(pose, prev, now, pose);
    prev = now;
  }
  const Eigen::Vector3d truth = w->Truth().robot_pose;
  const Eigen::Vector3d start(0, 0, 0.4);
  EXPECT_GT((truth - start).head<2>().norm() + std::abs(truth.z() - start.z()), 0.3) << "the robot did not move";
  EXPECT_NEAR(pose.x(), truth.x(), 0.01);
  EXPECT_NEAR(pose.y(), truth.y(), 0.01);
  EXPECT_NEAR(std::remainder(pose.z() - truth.z(), 2 * kPi), 0.0, 0.01);
  // The commanded speed is reached (after the acceleration ramp).
  const Eigen::Vector2d v_world(w->data()->qvel[0], w->data()->qvel[1]);
  EXPECT_NEAR(v_world.norm(), std::hypot(GetParam().forward, GetParam().lateral), 0.02);
}

INSTANTIATE_TEST_SUITE_P(Motions, EncoderTest,
                         ::testing::Values(Motion{0.4, 0, 0}, Motion{-0.3, 0, 0}, Motion{0, 0.4, 0}, Motion{0, 0, 1.0},
                                           Motion{0.3, -0.2, 0.5}, Motion{0.8, 0.8, -2.0}));

TEST(WorldTest, ForwardMotionTurnsAllWheelsForward) {
  auto w = Make(Room(6.0));
  ASSERT_TRUE(w);
  autonomy::CommandFrame c;
  c.base.forward = 0.5;
  w->Apply(c);
  StepFor(*w, 1.0);
  const autonomy::SensorFrame f = w->ReadSensors();
  for (double a : f.wheels.angles) EXPECT_GT(a, 0.0);
  EXPECT_GT(w->Truth().robot_pose.x(), 0.3);
}

TEST(WorldTest, WheelSlipPerturbsEncoders) {
  Scenario s = Room(6.0);
  s.noise.wheel_slip = 0.2;
  auto w = Make(s);
  ASSERT_TRUE(w);
  autonomy::CommandFrame c;
  c.base.forward = 0.5;
  w->Apply(c);
  StepFor(*w, 1.0);
  const auto a = w->ReadSensors().wheels.angles;
  EXPECT_GT(std::abs(a[0] - a[1]) + std::abs(a[2] - a[3]), 1e-4);
}

TEST(WorldTest, CommandsAreClamped) {
  auto w = Make(Room(6.0));
  ASSERT_TRUE(w);
  autonomy::CommandFrame c;
  c.base = {5.0, -5.0, std::numeric_limits<double>::quiet_NaN()};
  c.arm_targets = std::array<double, 5>{10, -10, 0.5, std::numeric_limits<double>::infinity(), 0};
  c.casing_pan = 100.0;
  w->Apply(c);
  const autonomy::CommandFrame& last = w->last_command();
  EXPECT_DOUBLE_EQ(last.base.forward, World::kMaxLinearSpeed);
  EXPECT_DOUBLE_EQ(last.base.lateral, -World::kMaxLinearSpeed);
  EXPECT_DOUBLE_EQ(last.base.yaw_rate, 0.0);
  ASSERT_TRUE(last.arm_targets);
  EXPECT_NEAR((*last.arm_targets)[0], 169 * kPi / 180, 0.01);
  EXPECT_NEAR((*last.arm_targets)[1], -65 * kPi / 180, 0.01);
  EXPECT_DOUBLE_EQ((*last.arm_targets)[2], 0.5);
  EXPECT_DOUBLE_EQ((*last.arm_targets)[3], 0.0);  // non-finite: kept the previous target
  ASSERT_TRUE(last.casing_pan);
  EXPECT_LE(*last.casing_pan, kPi + 1e-9);
  // Unset fields keep their value.
  autonomy::CommandFrame next;
  w->Apply(next);
  EXPECT_DOUBLE_EQ((*w->last_command().arm_targets)[2], 0.5);
  // The acceleration limit holds: 0.1 s after the command the base is below 1.5 m/s^2 * 0.1 s.
  c = autonomy::CommandFrame{};
  c.base.forward = 0.8;
  w->Apply(c);
  StepFor(*w, 0.1);
  EXPECT_LT(std::hypot(w->data()->qvel[0], w->data()->qvel[1]), World::kMaxLinearAccel * 0.1 + 0.01);
}

TEST(WorldTest, ArmAndGripperFollowTargets) {
  auto w = Make(Room(6.0));
  ASSERT_TRUE(w);
  autonomy::CommandFrame c;
  c.arm_targets = std::array<double, 5>{0.5, 0.3, -0.4, 0.2, 1.0};
  c.gripper_closed = false;
  c.casing_pan = 0.8;
  w->Apply(c);
  StepFor(*w, 2.0);
  autonomy::SensorFrame f = w->ReadSensors();
  for (size_t i = 0; i < 5; ++i) EXPECT_NEAR(f.arm.joints[i], (*c.arm_targets)[i], 0.05) << "joint " << i;
  EXPECT_NEAR(f.casing_pan, 0.8, 0.05);
  EXPECT_GT(f.arm.gripper_opening, 0.07);
  c = autonomy::CommandFrame{};
  c.gripper_closed = true;
  w->Apply(c);
  StepFor(*w, 1.0);
  f = w->ReadSensors();
  EXPECT_LT(f.arm.gripper_opening, 0.01);
}

TEST(WorldTest, GpsFollowsLocalizationMode) {
  for (LocalizationMode mode : {LocalizationMode::kGpsAlways, LocalizationMode::kGpsPeriodic, LocalizationMode::kNone}) {
    Scenario s = Room(6.0, 0.25);
    s.localization = mode;
    auto w = Make(s);
    ASSERT_TRUE(w);
    SimRobotIO io(*w);
    int positions = 0, yaws = 0, ticks = 0;
    std::vector<double> position_times;
    while (w->time() < 125.0) {
      const autonomy::SensorFrame& f = io.Tick();
      ++ticks;
      if (f.gps.position) {
        ++positions;
        position_times.push_back(f.time);
        EXPECT_NEAR(f.gps.position->x(), 0.0, 1e-6);
      }
      if (f.gps.yaw) {
        ++yaws;
        EXPECT_NEAR(*f.gps.yaw, 0.25, 1e-6);
      }
      io.StepControlPeriod();
    }
    switch (mode) {
      case LocalizationMode::kGpsAlways:
        EXPECT_EQ(positions, ticks);
        EXPECT_EQ(yaws, ticks);
        break;
      case LocalizationMode::kGpsPeriodic:
        EXPECT_EQ(yaws, ticks);
        ASSERT_EQ(positions, 3);  // t = 0, 60, 120
        EXPECT_NEAR(position_times[0], 0.0, 1e-9);
        EXPECT_NEAR(position_times[1], 60.0, 0.051);
        EXPECT_NEAR(position_times[2], 120.0, 0.051);
        break;
      case LocalizationMode::kNone:
        EXPECT_EQ(positions, 0);
        EXPECT_EQ(yaws, 0);
        break;
    }
  }
}

TEST(WorldTest, DepthScanSeesTable) {
  Scenario s = Room(4.0);
  s.tables[2].center = Eigen::Vector2d(1.2, 0.0);  // the hard table, 1.2 m ahead
  s.robot_start = Eigen::Vector3d(0, 0, 0);
  s.noise.depth_stddev = 0.0;
  auto w = Make(s);
  ASSERT_TRUE(w);
  autonomy::CommandFrame c;
  c.casing_pan = 0.0;
  c.depth_view_angle = kPi / 4;
  w->Apply(c);
  w->Step();
  autonomy::SensorFrame f = w->ReadSensors();
  ASSERT_TRUE(f.depth);
  EXPECT_NEAR(f.depth->view_angle, kPi / 4, 1e-12);
  EXPECT_GT(f.depth->points.size(), 1000u);
  int top = 0;
  for (const Eigen::Vector3f& p : f.depth->points) {
    const double r = std::hypot(p.x() - (1.2 - 0.0), p.y());
    EXPECT_LT((p.cast<double>() - f.depth->sensor_origin).norm(), 5.0 + 1e-6);
    if (std::abs(p.z() - 0.185) < 1e-3 && r < 0.4) ++top;
  }
  EXPECT_GT(top, 50);
  // Delivered once.
  EXPECT_FALSE(w->ReadSensors().depth);
  // Detail view: a narrower cone, the same number of rays.
  c = autonomy::CommandFrame{};
  c.depth_view_angle = kPi / 8;
  w->Apply(c);
  f = w->ReadSensors();
  ASSERT_TRUE(f.depth);
  for (const Eigen::Vector3f& p : f.depth->points) {
    const Eigen::Vector3d v = p.cast<double>() - f.depth->sensor_origin;
    EXPECT_LT(std::abs(std::atan2(v.y(), v.x())), kPi / 16 + 0.01);
  }
}

TEST(WorldTest, DepthTurnsWithTheCasing) {
  Scenario s = Room(4.0);
  s.tables[2].center = Eigen::Vector2d(0.0, 1.5);  // to the left
  s.noise.depth_stddev = 0.0;
  auto w = Make(s);
  ASSERT_TRUE(w);
  autonomy::CommandFrame c;
  c.casing_pan = kPi / 2;
  w->Apply(c);
  StepFor(*w, 3.0);
  c = autonomy::CommandFrame{};
  c.depth_view_angle = kPi / 4;
  w->Apply(c);
  const autonomy::SensorFrame f = w->ReadSensors();
  ASSERT_TRUE(f.depth);
  EXPECT_NEAR(f.depth->pan, kPi / 2, 0.05);
  int top = 0;
  for (const Eigen::Vector3f& p : f.depth->points) top += std::abs(p.z() - 0.185) < 2e-3 && std::hypot(p.x(), p.y() - 1.5) < 0.4;
  EXPECT_GT(top, 50);
}

TEST(WorldTest, CountsWallContacts) {
  auto w = Make(Room(1.5));
  ASSERT_TRUE(w);
  EXPECT_EQ(w->Truth().wall_contacts, 0u);
  autonomy::CommandFrame c;
  c.base.forward = 0.5;
  w->Apply(c);
  StepFor(*w, 4.0);
  const GroundTruth t = w->Truth();
  EXPECT_GE(t.wall_contacts, 1u);
  EXPECT_GT(t.contact_steps, 100u);
  EXPECT_LT(t.robot_pose.x(), 1.45 - 0.285 + 0.02);  // stopped by the wall
  w->Reset();
  EXPECT_EQ(w->Truth().wall_contacts, 0u);
  EXPECT_EQ(w->Truth().contact_steps, 0u);
}

TEST(WorldTest, DetectsDivergenceAndResetRecovers) {
  auto w = Make(Room(3.0));
  ASSERT_TRUE(w);
  StepFor(*w, 0.1);
  EXPECT_FALSE(w->diverged());
  w->mutable_data()->qvel[0] = std::numeric_limits<double>::quiet_NaN();
  w->Step();
  EXPECT_TRUE(w->diverged());
  EXPECT_FALSE(w->divergence_reason().empty());
  const double t = w->time();
  w->Step();
  EXPECT_DOUBLE_EQ(w->time(), t);  // frozen once diverged
  w->Reset();
  EXPECT_FALSE(w->diverged());
  EXPECT_DOUBLE_EQ(w->time(), 0.0);
  StepFor(*w, 0.1);
  EXPECT_FALSE(w->diverged());
}

TEST(WorldTest, ObjectsSleepFarFromTheRobotAndWakeNearIt) {
  Scenario s = DefaultHouse();
  auto w = Make(s);
  ASSERT_TRUE(w);
  StepFor(*w, 2.0);
  EXPECT_EQ(w->sleeping_objects(), 10);
  const GroundTruth before = w->Truth();
  // Put the robot next to the easy table (the dining room, table at (0.3, -4.2)): the
  // base's planar joints are world offsets, so shift them by the wanted displacement.
  const Eigen::Vector2d target(0.3, -3.0);
  mjData* d = w->mutable_data();
  d->qpos[0] += target.x() - before.robot_pose.x();
  d->qpos[1] += target.y() - before.robot_pose.y();
  w->Step();
  ASSERT_LT((w->Truth().robot_pose.head<2>() - target).norm(), 0.01);
  EXPECT_EQ(w->sleeping_objects(), 5);  // the hard table's objects still sleep
  StepFor(*w, 1.0);
  const GroundTruth after = w->Truth();
  for (size_t i = 0; i < after.objects.size(); ++i) {
    EXPECT_LT((after.objects[i].position - before.objects[i].position).norm(), 2e-3) << after.objects[i].name;
    EXPECT_EQ(after.objects[i].on_table, s.objects[i].table);
  }
}

TEST(WorldTest, ResetRestoresStart) {
  auto w = Make(DefaultHouse());
  ASSERT_TRUE(w);
  autonomy::CommandFrame c;
  c.base = {0.5, 0.0, 0.5};
  w->Apply(c);
  StepFor(*w, 1.0);
  EXPECT_GT((w->Truth().robot_pose - Eigen::Vector3d(-5.5, 0, 0)).norm(), 0.1);
  w->Reset();
  EXPECT_NEAR((w->Truth().robot_pose - Eigen::Vector3d(-5.5, 0, 0)).norm(), 0.0, 1e-9);
  EXPECT_DOUBLE_EQ(w->last_command().base.forward, 0.0);
  for (double a : w->ReadSensors().wheels.angles) EXPECT_DOUBLE_EQ(a, 0.0);
}

TEST(WorldTest, SameSeedSameNoise) {
  Scenario s = Room(2.0);
  s.noise.lidar_range_stddev = 0.01;
  auto a = Make(s), b = Make(s);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->ScanLidar().ranges, b->ScanLidar().ranges);
}

}  // namespace
}  // namespace youbot::sim
