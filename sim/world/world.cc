// World: MJCF assembly, physics stepping, sensors with noise, ground truth.
#include "sim/world/world.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <sstream>

#include <mujoco/mujoco.h>

#include "sim/world/ray_caster.h"

namespace youbot::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr const char* kWorldFileName = "youbot_world__generated.xml";

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
struct VfsDeleter {
  void operator()(mjVFS* v) const {
    mj_deleteVFS(v);
    delete v;
  }
};

std::string F(double v) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.9g", v);
  return buf;
}

std::string Rgba(const std::array<float, 4>& c) {
  return F(c[0]) + " " + F(c[1]) + " " + F(c[2]) + " " + F(c[3]);
}

Eigen::Quaterniond FromRpy(const Eigen::Vector3d& rpy) {
  return Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX());
}

std::string Quat(const Eigen::Quaterniond& q) { return F(q.w()) + " " + F(q.x()) + " " + F(q.y()) + " " + F(q.z()); }

double WrapAngle(double a) { return std::remainder(a, 2 * kPi); }

double ObjectMass(const Object& o) {
  constexpr double kDensity = 700.0;  // kg/m^3: light wood or packed cardboard
  const double volume = o.shape == ObjectShape::kBox ? o.size.x() * o.size.y() * o.size.z()
                                                     : kPi / 4 * o.size.x() * o.size.x() * o.size.z();
  return std::clamp(volume * kDensity, 0.05, 0.5);
}

using RowMat3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
Eigen::Map<const RowMat3> Mat(const mjtNum* m) { return Eigen::Map<const RowMat3>(m); }
Eigen::Vector3d Vec(const mjtNum* v) { return Eigen::Vector3d(v[0], v[1], v[2]); }

}  // namespace

struct World::Impl {
  Scenario scenario;
  std::unique_ptr<mjModel, ModelDeleter> model;
  std::unique_ptr<mjData, DataDeleter> data;

  // Model indices.
  int q_x = 0, q_y = 0, q_yaw = 0;
  int act_vx = 0, act_vy = 0, act_vyaw = 0;
  std::array<int, 4> wheel_q{}, wheel_v{};
  std::array<int, 5> arm_q{}, arm_act{};
  std::array<Eigen::Vector2d, 5> arm_range;
  std::array<int, 2> finger_q{}, finger_act{};
  double finger_open = 0.04;
  double finger_gap0 = 0.0;  // m between the pads with both fingers at 0
  int casing_q = 0, casing_act = 0;
  Eigen::Vector2d casing_range{-kPi, kPi};
  int lidar_site = 0, depth_site = 0, base_site = 0;
  std::vector<int> object_q;   // qpos address of each object's free joint

  // Object sleeping: objects at rest far from the robot are frozen where they settled, with
  // their contacts off, until the robot (or a moving object) comes near. MuJoCo 2.2 has no
  // sleeping of its own and resting contacts dominate the cost of a step.
  struct Sleeper {
    int geom = 0, qpos = 0, dof = 0, contype = 0, conaffinity = 0;
    bool asleep = false;
    double still = 0.0;  // s at rest
    Eigen::Matrix<double, 7, 1> rest = Eigen::Matrix<double, 7, 1>::Zero();
    Eigen::Matrix<double, 7, 1> anchor = Eigen::Matrix<double, 7, 1>::Zero();  // pose at the start of the rest
  };
  std::vector<Sleeper> sleepers;
  bool sleeping_enabled = true;
  int sleep_check_countdown = 0;
  std::vector<char> robot_geom, obstacle_geom;

  // Base pose at qpos = 0: site(q) = anchor0 + (qx, qy) + Rz(qyaw) (site0 - anchor0).
  Eigen::Vector2d anchor0 = Eigen::Vector2d::Zero(), site0 = Eigen::Vector2d::Zero();
  double yaw0 = 0.0;
  Eigen::Vector3d lidar_mount = Eigen::Vector3d::Zero();

  std::unique_ptr<RayCaster> caster;
  std::vector<Eigen::Vector3d> lidar_local;  // unit ray directions in the lidar site frame
  std::vector<Eigen::Vector3d> dirs;
  std::vector<double> dists;
  int depth_resolution = 64;

  // State.
  autonomy::CommandFrame command;
  autonomy::BaseVelocity base_target, base_current;
  std::optional<double> depth_request;
  std::array<double, 4> wheel_angles{};
  double next_gps = 0.0;
  std::vector<int64_t> pairs, prev_pairs;
  uint64_t wall_contacts = 0, contact_steps = 0;
  bool diverged = false;
  std::string reason;
  std::array<int, mjNWARNING> warnings{};
  bool kinematics_fresh = false;
  std::mt19937 rng;
  std::normal_distribution<double> normal{0.0, 1.0};

  double Gauss(double stddev) { return stddev > 0 ? stddev * normal(rng) : 0.0; }

  Eigen::Vector2d BaseXy(double qx, double qy, double qyaw) const {
    return anchor0 + Eigen::Vector2d(qx, qy) + Eigen::Rotation2Dd(qyaw) * (site0 - anchor0);
  }
  Eigen::Vector3d RobotPose() const {
    const mjtNum* q = data->qpos;
    const Eigen::Vector2d xy = BaseXy(q[q_x], q[q_y], q[q_yaw]);
    return Eigen::Vector3d(xy.x(), xy.y(), WrapAngle(yaw0 + q[q_yaw]));
  }

  void Refresh() {
    if (!kinematics_fresh) {
      mj_kinematics(model.get(), data.get());
      kinematics_fresh = true;
    }
  }

  void ApplyControls() {
    mjtNum* ctrl = data->ctrl;
    for (int i = 0; i < 5; ++i) ctrl[arm_act[static_cast<size_t>(i)]] = command.arm_targets.value_or(std::array<double, 5>{})[static_cast<size_t>(i)];
    const double finger = command.gripper_closed.value_or(false) ? 0.0 : finger_open;
    ctrl[finger_act[0]] = finger;
    ctrl[finger_act[1]] = finger;
    ctrl[casing_act] = command.casing_pan.value_or(0.0);
  }

  void ResetState() {
    WakeAll();
    sleep_check_countdown = 0;
    mj_resetData(model.get(), data.get());
    const Eigen::Vector3d& start = scenario.robot_start;
    const double qyaw = start.z() - yaw0;
    const Eigen::Vector2d q = start.head<2>() - anchor0 - Eigen::Rotation2Dd(qyaw) * (site0 - anchor0);
    data->qpos[q_x] = q.x();
    data->qpos[q_y] = q.y();
    data->qpos[q_yaw] = qyaw;
    command = autonomy::CommandFrame{};
    command.arm_targets = std::array<double, 5>{};
    command.gripper_closed = false;
    command.casing_pan = 0.0;
    base_target = base_current = autonomy::BaseVelocity{};
    depth_request.reset();
    wheel_angles = {};
    next_gps = 0.0;
    pairs.clear();
    prev_pairs.clear();
    wall_contacts = contact_steps = 0;
    diverged = false;
    reason.clear();
    rng.seed(scenario.noise.seed);
    normal.reset();
    ApplyControls();
    mj_forward(model.get(), data.get());
    for (int w = 0; w < mjNWARNING; ++w) warnings[static_cast<size_t>(w)] = data->warning[w].number;
    kinematics_fresh = true;
  }

  bool CheckDivergence() {
    static constexpr std::pair<int, const char*> kWatched[] = {
        {mjWARN_BADQPOS, "bad qpos"},       {mjWARN_BADQVEL, "bad qvel"},
        {mjWARN_BADQACC, "bad qacc"},       {mjWARN_BADCTRL, "bad ctrl"},
        {mjWARN_CONTACTFULL, "contact buffer full"}, {mjWARN_CNSTRFULL, "constraint buffer full"}};
    for (const auto& [w, what] : kWatched) {
      if (data->warning[w].number > warnings[static_cast<size_t>(w)]) {
        reason = std::string("MuJoCo warning: ") + what + " at t=" + F(data->time);
        return diverged = true;
      }
    }
    for (int i = 0; i < model->nq; ++i) {
      if (!std::isfinite(data->qpos[i])) {
        reason = "non-finite qpos at t=" + F(data->time);
        return diverged = true;
      }
    }
    for (int i = 0; i < model->nv; ++i) {
      if (!std::isfinite(data->qvel[i]) || !std::isfinite(data->qacc[i])) {
        reason = "non-finite qvel/qacc at t=" + F(data->time);
        return diverged = true;
      }
    }
    return false;
  }

  void CountContacts() {
    pairs.clear();
    const int ngeom = model->ngeom;
    for (int i = 0; i < data->ncon; ++i) {
      const mjContact& c = data->contact[i];
      int robot = -1, other = -1;
      if (robot_geom[static_cast<size_t>(c.geom1)] && obstacle_geom[static_cast<size_t>(c.geom2)]) {
        robot = c.geom1;
        other = c.geom2;
      } else if (robot_geom[static_cast<size_t>(c.geom2)] && obstacle_geom[static_cast<size_t>(c.geom1)]) {
        robot = c.geom2;
        other = c.geom1;
      } else {
        continue;
      }
      pairs.push_back(static_cast<int64_t>(robot) * ngeom + other);
    }
    if (pairs.empty()) {
      prev_pairs.clear();
      return;
    }
    std::sort(pairs.begin(), pairs.end());
    pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
    for (int64_t p : pairs) {
      if (!std::binary_search(prev_pairs.begin(), prev_pairs.end(), p)) ++wall_contacts;
    }
    ++contact_steps;
    std::swap(pairs, prev_pairs);
  }

  static constexpr double kWakeDistance = 1.5;    // m from the robot's centre to an object
  static constexpr double kSleepDistance = 1.8;   // m, with hysteresis
  // At rest: moved less than kRestMotion (m, and rad) over kRestTime. Resting contacts
  // with MuJoCo's convex collider vibrate at a few mm/s without going anywhere, so rest is
  // judged by displacement, not velocity.
  static constexpr double kRestMotion = 1e-3;
  static constexpr double kRestTime = 0.5;        // s
  static constexpr double kGroupDistance = 1.0;   // m: objects this close sleep and wake together

  void SetAsleep(Sleeper& o, bool asleep) {
    mjModel* m = model.get();
    o.asleep = asleep;
    m->geom_contype[o.geom] = asleep ? 0 : o.contype;
    m->geom_conaffinity[o.geom] = asleep ? 0 : o.conaffinity;
    for (int k = 0; k < 7; ++k) {
      if (asleep) o.rest[k] = data->qpos[o.qpos + k];
    }
    for (int k = 0; k < 6; ++k) data->qvel[o.dof + k] = 0.0;
    for (int k = 0; k < 7; ++k) o.anchor[k] = data->qpos[o.qpos + k];
    o.still = 0.0;
  }

  void WakeAll() {
    for (Sleeper& o : sleepers) {
      if (o.asleep) SetAsleep(o, false);
      o.still = 0.0;
    }
  }

  Eigen::Vector2d ObjectXy(const Sleeper& o) const { return Eigen::Vector2d(data->qpos[o.qpos], data->qpos[o.qpos + 1]); }

  // Groups objects (transitively) closer than kGroupDistance; returns a group id per object.
  std::vector<int> Groups() const {
    const size_t n = sleepers.size();
    std::vector<int> group(n, -1);
    int next = 0;
    for (size_t i = 0; i < n; ++i) {
      if (group[i] >= 0) continue;
      group[i] = next;
      std::vector<size_t> stack{i};
      while (!stack.empty()) {
        const size_t a = stack.back();
        stack.pop_back();
        for (size_t b = 0; b < n; ++b) {
          if (group[b] < 0 && (ObjectXy(sleepers[a]) - ObjectXy(sleepers[b])).norm() < kGroupDistance) {
            group[b] = next;
            stack.push_back(b);
          }
        }
      }
      ++next;
    }
    return group;
  }

  void UpdateSleep() {
    if (sleepers.empty()) return;
    const Eigen::Vector2d robot = RobotPose().head<2>();
    bool wake = false;
    for (Sleeper& o : sleepers) {
      if (o.asleep) {
        for (int k = 0; k < 7; ++k) data->qpos[o.qpos + k] = o.rest[k];
        for (int k = 0; k < 6; ++k) data->qvel[o.dof + k] = 0.0;
        wake = wake || (ObjectXy(o) - robot).norm() < kWakeDistance;
      }
    }
    const bool tick = --sleep_check_countdown <= 0;
    if (tick) {
      sleep_check_countdown = kStepsPerTick;
      for (Sleeper& o : sleepers) {
        if (o.asleep) continue;
        const Eigen::Map<const Eigen::Matrix<double, 7, 1>> q(data->qpos + o.qpos);
        const Eigen::Quaterniond a(o.anchor[3], o.anchor[4], o.anchor[5], o.anchor[6]), b(q[3], q[4], q[5], q[6]);
        if ((q.head<3>() - o.anchor.head<3>()).norm() < kRestMotion && a.angularDistance(b) < kRestMotion) {
          o.still += kControlPeriod;
        } else {
          o.still = 0.0;
          o.anchor = q;
        }
      }
    }
    // A moving object near a sleeping one wakes it too (checked once per tick).
    for (const Sleeper& a : sleepers) {
      if (!tick || a.asleep || a.still > 0.0) continue;
      for (const Sleeper& b : sleepers) {
        wake = wake || (b.asleep && (ObjectXy(a) - ObjectXy(b)).norm() < 0.3);
      }
    }
    if (wake) {
      const std::vector<int> group = Groups();
      std::vector<char> wake_group(sleepers.size(), 0);
      for (size_t i = 0; i < sleepers.size(); ++i) {
        const Sleeper& o = sleepers[i];
        if (!o.asleep) {
          if (o.still == 0.0) wake_group[static_cast<size_t>(group[i])] = 1;
        } else if ((ObjectXy(o) - robot).norm() < kWakeDistance) {
          wake_group[static_cast<size_t>(group[i])] = 1;
        }
      }
      for (size_t i = 0; i < sleepers.size(); ++i) {
        if (sleepers[i].asleep && wake_group[static_cast<size_t>(group[i])]) SetAsleep(sleepers[i], false);
      }
    }
    if (!tick) return;
    const std::vector<int> group = Groups();
    std::vector<char> can_sleep(sleepers.size(), 1);
    for (size_t i = 0; i < sleepers.size(); ++i) {
      const Sleeper& o = sleepers[i];
      if (o.asleep) continue;
      if (o.still < kRestTime || (ObjectXy(o) - robot).norm() < kSleepDistance) can_sleep[static_cast<size_t>(group[i])] = 0;
    }
    for (size_t i = 0; i < sleepers.size(); ++i) {
      if (!sleepers[i].asleep && can_sleep[static_cast<size_t>(group[i])]) SetAsleep(sleepers[i], true);
    }
  }

  void Step() {
    if (diverged) return;
    constexpr double dt = kPhysicsStep;
    const auto ramp = [](double cur, double target, double step) { return cur + std::clamp(target - cur, -step, step); };
    base_current.forward = ramp(base_current.forward, base_target.forward, kMaxLinearAccel * dt);
    base_current.lateral = ramp(base_current.lateral, base_target.lateral, kMaxLinearAccel * dt);
    base_current.yaw_rate = ramp(base_current.yaw_rate, base_target.yaw_rate, kMaxYawAccel * dt);

    mjtNum* q = data->qpos;
    const double yaw = yaw0 + q[q_yaw];
    const double c = std::cos(yaw), s = std::sin(yaw);
    data->ctrl[act_vx] = c * base_current.forward - s * base_current.lateral;
    data->ctrl[act_vy] = s * base_current.forward + c * base_current.lateral;
    data->ctrl[act_vyaw] = base_current.yaw_rate;

    const Eigen::Vector3d before(q[q_x], q[q_y], q[q_yaw]);
    mj_step(model.get(), data.get());
    kinematics_fresh = false;
    if (CheckDivergence()) return;

    // Wheels follow the base's actual motion this step (mecanum inverse kinematics).
    const Eigen::Vector2d xy0 = BaseXy(before.x(), before.y(), before.z());
    const Eigen::Vector2d xy1 = BaseXy(q[q_x], q[q_y], q[q_yaw]);
    const double dyaw = q[q_yaw] - before.z();
    const double mid = yaw0 + before.z() + dyaw / 2;
    const Eigen::Vector2d d = Eigen::Rotation2Dd(-mid) * (xy1 - xy0);
    const double l = kWheelLx + kWheelLy;
    const std::array<double, 4> inc{(d.x() - d.y() - l * dyaw) / kWheelRadius, (d.x() + d.y() + l * dyaw) / kWheelRadius,
                                    (d.x() + d.y() - l * dyaw) / kWheelRadius, (d.x() - d.y() + l * dyaw) / kWheelRadius};
    for (size_t i = 0; i < 4; ++i) {
      const double slipped = inc[i] * (1.0 + Gauss(scenario.noise.wheel_slip));
      wheel_angles[i] += slipped;
      q[wheel_q[i]] = wheel_angles[i];
      data->qvel[wheel_v[i]] = slipped / dt;
    }
    CountContacts();
    if (sleeping_enabled) UpdateSleep();
  }

  autonomy::LidarScan ScanLidar() {
    Refresh();
    autonomy::LidarScan scan;
    scan.stamp = data->time;
    scan.angle_min = -kLidarFov / 2;
    scan.angle_increment = kLidarFov / (kLidarRays - 1);
    scan.range_max = kLidarRange;
    scan.mount = lidar_mount;
    const Eigen::Vector3d origin = Vec(data->site_xpos + 3 * lidar_site);
    const auto R = Mat(data->site_xmat + 9 * lidar_site);
    dirs.resize(lidar_local.size());
    for (size_t i = 0; i < lidar_local.size(); ++i) dirs[i] = R * lidar_local[i];
    caster->Cast(data.get(), origin, dirs, kLidarRange, &dists);
    scan.ranges.resize(dists.size());
    for (size_t i = 0; i < dists.size(); ++i) {
      double r = dists[i];
      if (r < kLidarRange) r = std::clamp(r + Gauss(scenario.noise.lidar_range_stddev), 0.0, kLidarRange);
      scan.ranges[i] = static_cast<float>(r);
    }
    return scan;
  }

  autonomy::DepthCloud ScanDepth(double view_angle) {
    Refresh();
    view_angle = std::isfinite(view_angle) ? std::clamp(view_angle, 0.01, kPi / 2) : kDepthViewDefault;
    autonomy::DepthCloud cloud;
    cloud.stamp = data->time;
    cloud.pan = data->qpos[casing_q];
    cloud.view_angle = view_angle;
    const Eigen::Vector3d base_pos = Vec(data->site_xpos + 3 * base_site);
    const RowMat3 base_R = Mat(data->site_xmat + 9 * base_site);
    const Eigen::Vector3d origin = Vec(data->site_xpos + 3 * depth_site);
    const auto R = Mat(data->site_xmat + 9 * depth_site);
    cloud.sensor_origin = base_R.transpose() * (origin - base_pos);
    const int n = depth_resolution;
    const double half = std::tan(view_angle / 2);
    dirs.resize(static_cast<size_t>(n) * static_cast<size_t>(n));
    for (int row = 0; row < n; ++row) {
      const double v = half * (1.0 - 2.0 * (row + 0.5) / n);
      for (int col = 0; col < n; ++col) {
        const double u = half * (1.0 - 2.0 * (col + 0.5) / n);
        dirs[static_cast<size_t>(row * n + col)] = R * Eigen::Vector3d(1.0, u, v).normalized();
      }
    }
    caster->Cast(data.get(), origin, dirs, kDepthRange, &dists);
    cloud.points.reserve(dirs.size());
    for (size_t i = 0; i < dirs.size(); ++i) {
      if (dists[i] >= kDepthRange) continue;
      const double r = std::max(0.0, dists[i] + Gauss(scenario.noise.depth_stddev));
      cloud.points.push_back((base_R.transpose() * (origin + r * dirs[i] - base_pos)).cast<float>());
    }
    return cloud;
  }
};

std::string World::ModelsDir() {
  if (const char* dir = std::getenv("YOUBOT_SIM_DIR"); dir && *dir) return std::string(dir) + "/models";
#ifdef YOUBOT_SIM_MODELS_DIR
  return YOUBOT_SIM_MODELS_DIR;
#else
  return "sim/models";
#endif
}

std::string World::BuildMjcf(const Scenario& s) {
  // Floor: covers everything in the scenario with a margin.
  Eigen::Vector2d lo = s.robot_start.head<2>(), hi = lo;
  for (const Wall& w : s.walls) {
    lo = lo.cwiseMin(w.start).cwiseMin(w.end);
    hi = hi.cwiseMax(w.start).cwiseMax(w.end);
  }
  for (const Table& t : s.tables) {
    lo = lo.cwiseMin(t.center - Eigen::Vector2d::Constant(t.radius));
    hi = hi.cwiseMax(t.center + Eigen::Vector2d::Constant(t.radius));
  }
  const Eigen::Vector2d center = (lo + hi) / 2, half = (hi - lo) / 2 + Eigen::Vector2d::Constant(2.0);

  std::ostringstream x;
  x << "<mujoco model=\"youbot_world\">\n"
       "  <compiler angle=\"radian\" autolimits=\"true\"/>\n"
       "  <include file=\"physics_options.xml\"/>\n"
       "  <include file=\"youbot.xml\"/>\n"
       "  <visual><headlight ambient=\"0.35 0.35 0.35\" diffuse=\"0.5 0.5 0.5\"/></visual>\n"
       "  <default>\n"
       "    <default class=\"world_static\"><geom contype=\"1\" conaffinity=\"1\" condim=\"3\" friction=\"0.8 0.005 0.0001\"/></default>\n"
       // Rolling friction on the floor so that a fallen cylinder stops instead of rolling on.
       "    <default class=\"world_floor\"><geom contype=\"1\" conaffinity=\"1\" condim=\"6\" friction=\"0.8 0.005 0.002\"/></default>\n"
       "    <default class=\"world_object\"><geom contype=\"1\" conaffinity=\"1\" condim=\"6\" group=\"3\" friction=\"0.9 0.005 0.001\"/></default>\n"
       "  </default>\n"
       "  <worldbody>\n"
       "    <light name=\"sun\" directional=\"true\" pos=\"0 0 10\" dir=\"0.2 0.3 -1\" diffuse=\"0.6 0.6 0.6\"/>\n";
  x << "    <geom name=\"floor\" class=\"world_floor\" type=\"plane\" group=\"0\" size=\"" << F(half.x()) << " " << F(half.y())
    << " 0.1\" pos=\"" << F(center.x()) << " " << F(center.y()) << " 0\" rgba=\"0.86 0.85 0.82 1\"/>\n";
  for (size_t i = 0; i < s.walls.size(); ++i) {
    const Wall& w = s.walls[i];
    const Eigen::Vector2d d = w.end - w.start, mid = (w.start + w.end) / 2;
    const double yaw = std::atan2(d.y(), d.x());
    x << "    <geom name=\"wall_" << i << "\" class=\"world_static\" type=\"box\" group=\"0\" size=\"" << F(d.norm() / 2) << " "
      << F(w.thickness / 2) << " " << F(w.height / 2) << "\" pos=\"" << F(mid.x()) << " " << F(mid.y()) << " "
      << F(w.height / 2) << "\" quat=\"" << Quat(Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())))
      << "\" rgba=\"0.78 0.76 0.72 1\"/>\n";
  }
  for (const Table& t : s.tables) {
    x << "    <geom name=\"" << t.name << "\" class=\"world_static\" type=\"cylinder\" group=\"2\" size=\"" << F(t.radius)
      << " " << F(t.height / 2) << "\" pos=\"" << F(t.center.x()) << " " << F(t.center.y()) << " " << F(t.height / 2)
      << "\" rgba=\"0.55 0.36 0.2 1\"/>\n";
  }
  for (const Object& o : s.objects) {
    const std::string size = o.shape == ObjectShape::kBox
                                 ? F(o.size.x() / 2) + " " + F(o.size.y() / 2) + " " + F(o.size.z() / 2)
                                 : F(o.size.x() / 2) + " " + F(o.size.z() / 2);
    x << "    <body name=\"" << o.name << "\" pos=\"" << F(o.position.x()) << " " << F(o.position.y()) << " "
      << F(o.position.z()) << "\" quat=\"" << Quat(FromRpy(o.rpy)) << "\">\n"
      << "      <freejoint name=\"" << o.name << "\"/>\n"
      << "      <geom name=\"" << o.name << "\" class=\"world_object\" type=\""
      << (o.shape == ObjectShape::kBox ? "box" : "cylinder") << "\" size=\"" << size << "\" mass=\"" << F(ObjectMass(o))
      << "\" rgba=\"" << Rgba(o.rgba) << "\"/>\n"
      << "    </body>\n";
  }
  x << "  </worldbody>\n</mujoco>\n";
  return x.str();
}

std::unique_ptr<World> World::Create(const Scenario& scenario, std::string* error) {
  std::string scratch;
  if (!error) error = &scratch;
  error->clear();
  // Every scenario, however made, passes the same validation as a loaded file.
  ScenarioResult checked = ParseScenario(ScenarioToJson(scenario));
  if (!checked.scenario) {
    *error = "invalid scenario: " + checked.error;
    return nullptr;
  }

  auto impl = std::make_unique<Impl>();
  impl->scenario = scenario;
  const std::string xml = BuildMjcf(scenario);
  const std::string dir = ModelsDir();
  const std::string path = dir + "/" + kWorldFileName;
  {
    std::unique_ptr<mjVFS, VfsDeleter> vfs(new mjVFS);
    mj_defaultVFS(vfs.get());
    if (mj_makeEmptyFileVFS(vfs.get(), kWorldFileName, static_cast<int>(xml.size())) != 0) {
      *error = "cannot create the world file in MuJoCo's VFS";
      return nullptr;
    }
    const int index = mj_findFileVFS(vfs.get(), kWorldFileName);
    std::memcpy(vfs->filedata[index], xml.data(), xml.size());
    char err[1024] = "";
    impl->model.reset(mj_loadXML(path.c_str(), vfs.get(), err, sizeof(err)));
    if (!impl->model) {
      *error = std::string("MuJoCo could not load the world (models from ") + dir + "): " + err;
      return nullptr;
    }
  }
  mjModel* m = impl->model.get();
  impl->data.reset(mj_makeData(m));
  if (!impl->data) {
    *error = "mj_makeData failed";
    return nullptr;
  }

  std::string missing;
  const auto id = [&](mjtObj type, const std::string& name) {
    const int i = mj_name2id(m, type, name.c_str());
    if (i < 0) missing += (missing.empty() ? "" : ", ") + name;
    return std::max(i, 0);
  };
  const auto joint_q = [&](const std::string& name) { return m->jnt_qposadr[id(mjOBJ_JOINT, name)]; };
  Impl& w = *impl;
  w.q_x = joint_q("base_x");
  w.q_y = joint_q("base_y");
  w.q_yaw = joint_q("base_yaw");
  const int yaw_joint = id(mjOBJ_JOINT, "base_yaw");
  w.act_vx = id(mjOBJ_ACTUATOR, "base_vx");
  w.act_vy = id(mjOBJ_ACTUATOR, "base_vy");
  w.act_vyaw = id(mjOBJ_ACTUATOR, "base_vyaw");
  const char* wheels[4] = {"wheel_fl", "wheel_fr", "wheel_rl", "wheel_rr"};
  for (size_t i = 0; i < 4; ++i) {
    const int j = id(mjOBJ_JOINT, wheels[i]);
    w.wheel_q[i] = m->jnt_qposadr[j];
    w.wheel_v[i] = m->jnt_dofadr[j];
  }
  for (size_t i = 0; i < 5; ++i) {
    const std::string name = "arm_j" + std::to_string(i + 1);
    const int j = id(mjOBJ_JOINT, name);
    w.arm_q[i] = m->jnt_qposadr[j];
    w.arm_act[i] = id(mjOBJ_ACTUATOR, name);
    w.arm_range[i] = m->jnt_limited[j] ? Eigen::Vector2d(m->jnt_range[2 * j], m->jnt_range[2 * j + 1])
                                       : Eigen::Vector2d(-kPi, kPi);
  }
  const char* fingers[2] = {"finger_left", "finger_right"};
  for (size_t i = 0; i < 2; ++i) {
    w.finger_q[i] = joint_q(fingers[i]);
    w.finger_act[i] = id(mjOBJ_ACTUATOR, fingers[i]);
  }
  w.finger_open = m->actuator_ctrllimited[w.finger_act[0]] ? m->actuator_ctrlrange[2 * w.finger_act[0] + 1] : 0.04;
  const int casing_joint = id(mjOBJ_JOINT, "casing_pan");
  w.casing_q = m->jnt_qposadr[casing_joint];
  w.casing_act = id(mjOBJ_ACTUATOR, "casing_pan");
  if (m->jnt_limited[casing_joint]) w.casing_range = Eigen::Vector2d(m->jnt_range[2 * casing_joint], m->jnt_range[2 * casing_joint + 1]);
  w.lidar_site = id(mjOBJ_SITE, "lidar");
  w.depth_site = id(mjOBJ_SITE, "depth_camera");
  w.base_site = id(mjOBJ_SITE, "base_frame");
  const int base_body = id(mjOBJ_BODY, "base");
  for (const Object& o : scenario.objects) {
    const int body = id(mjOBJ_BODY, o.name);
    if (body <= 0 || m->body_jntadr[body] < 0) continue;
    const int joint = m->body_jntadr[body];
    w.object_q.push_back(m->jnt_qposadr[joint]);
    Impl::Sleeper sleeper;
    sleeper.geom = m->body_geomadr[body];
    sleeper.qpos = m->jnt_qposadr[joint];
    sleeper.dof = m->jnt_dofadr[joint];
    sleeper.contype = m->geom_contype[sleeper.geom];
    sleeper.conaffinity = m->geom_conaffinity[sleeper.geom];
    w.sleepers.push_back(sleeper);
  }
  if (!missing.empty()) {
    *error = "the robot model lacks: " + missing;
    return nullptr;
  }

  w.robot_geom.assign(static_cast<size_t>(m->ngeom), 0);
  w.obstacle_geom.assign(static_cast<size_t>(m->ngeom), 0);
  const int floor = mj_name2id(m, mjOBJ_GEOM, "floor");
  for (int g = 0; g < m->ngeom; ++g) {
    const int body = m->geom_bodyid[g];
    w.robot_geom[static_cast<size_t>(g)] = m->body_rootid[body] == base_body;
    w.obstacle_geom[static_cast<size_t>(g)] = body == 0 && g != floor && (m->geom_group[g] == 0 || m->geom_group[g] == 2);
  }

  // Frames at qpos = 0.
  mjData* d = w.data.get();
  mj_resetData(m, d);
  mj_kinematics(m, d);
  w.site0 = Vec(d->site_xpos + 3 * w.base_site).head<2>();
  w.anchor0 = Vec(d->xanchor + 3 * yaw_joint).head<2>();
  const auto base_R = Mat(d->site_xmat + 9 * w.base_site);
  w.yaw0 = std::atan2(base_R(1, 0), base_R(0, 0));
  const RowMat3 lidar_R = base_R.transpose() * Mat(d->site_xmat + 9 * w.lidar_site);
  const Eigen::Vector3d lidar_p = base_R.transpose() * (Vec(d->site_xpos + 3 * w.lidar_site) - Vec(d->site_xpos + 3 * w.base_site));
  w.lidar_mount = Eigen::Vector3d(lidar_p.x(), lidar_p.y(), std::atan2(lidar_R(1, 0), lidar_R(0, 0)));
  {
    // Gap between the pads at closed fingers: pad geoms are the collision geoms of the fingers.
    std::array<int, 2> pad{-1, -1};
    for (size_t k = 0; k < 2; ++k) {
      const int body = id(mjOBJ_BODY, fingers[k]);
      for (int g = 0; g < m->ngeom; ++g) {
        if (m->geom_bodyid[g] == body && (m->geom_contype[g] || m->geom_conaffinity[g])) pad[k] = g;
      }
    }
    if (pad[0] >= 0 && pad[1] >= 0) {
      const Eigen::Vector3d a = Vec(d->geom_xpos + 3 * pad[0]), b = Vec(d->geom_xpos + 3 * pad[1]);
      w.finger_gap0 = std::max(0.0, (a - b).norm() - m->geom_size[3 * pad[0] + 1] - m->geom_size[3 * pad[1] + 1]);
    }
  }

  std::array<mjtByte, mjNGROUP> groups{};
  groups.fill(1);
  groups[1] = 0;  // the robot
  w.caster = std::make_unique<RayCaster>(m, groups);
  for (int i = 0; i < kLidarRays; ++i) {
    const double a = -kLidarFov / 2 + i * kLidarFov / (kLidarRays - 1);
    w.lidar_local.emplace_back(std::cos(a), std::sin(a), 0.0);
  }
  w.ResetState();
  return std::unique_ptr<World>(new World(std::move(impl)));
}

World::World(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
World::~World() = default;

void World::Step() { impl_->Step(); }
double World::time() const { return impl_->data->time; }
void World::Reset() { impl_->ResetState(); }

autonomy::SensorFrame World::ReadSensors() {
  Impl& w = *impl_;
  w.Refresh();
  const mjtNum* q = w.data->qpos;
  autonomy::SensorFrame f;
  f.time = w.data->time;
  f.wheels.stamp = f.time;
  f.wheels.angles = w.wheel_angles;
  f.scan = w.ScanLidar();
  for (size_t i = 0; i < 5; ++i) f.arm.joints[i] = q[w.arm_q[i]];
  for (size_t i = 0; i < 2; ++i) f.arm.fingers[i] = q[w.finger_q[i]];
  f.arm.gripper_opening = w.finger_gap0 + f.arm.fingers[0] + f.arm.fingers[1];
  f.casing_pan = q[w.casing_q];
  if (w.depth_request) {
    f.depth = w.ScanDepth(*w.depth_request);
    w.depth_request.reset();
  }
  f.gps.stamp = f.time;
  const Eigen::Vector3d pose = w.RobotPose();
  switch (w.scenario.localization) {
    case LocalizationMode::kGpsAlways:
      f.gps.position = pose.head<2>();
      f.gps.yaw = pose.z();
      break;
    case LocalizationMode::kGpsPeriodic:
      f.gps.yaw = pose.z();
      if (f.time + 1e-9 >= w.next_gps) {
        f.gps.position = pose.head<2>();
        while (w.next_gps <= f.time + 1e-9) w.next_gps += kGpsPeriod;
      }
      break;
    case LocalizationMode::kNone:
      break;
  }
  return f;
}

void World::Apply(const autonomy::CommandFrame& c) {
  Impl& w = *impl_;
  const auto finite_or_zero = [](double v) { return std::isfinite(v) ? v : 0.0; };
  w.base_target.forward = std::clamp(finite_or_zero(c.base.forward), -kMaxLinearSpeed, kMaxLinearSpeed);
  w.base_target.lateral = std::clamp(finite_or_zero(c.base.lateral), -kMaxLinearSpeed, kMaxLinearSpeed);
  w.base_target.yaw_rate = std::clamp(finite_or_zero(c.base.yaw_rate), -kMaxYawRate, kMaxYawRate);
  w.command.base = w.base_target;
  if (c.arm_targets) {
    std::array<double, 5> t = *w.command.arm_targets;
    for (size_t i = 0; i < 5; ++i) {
      if (std::isfinite((*c.arm_targets)[i])) t[i] = std::clamp((*c.arm_targets)[i], w.arm_range[i].x(), w.arm_range[i].y());
    }
    w.command.arm_targets = t;
  }
  if (c.gripper_closed) w.command.gripper_closed = *c.gripper_closed;
  if (c.casing_pan && std::isfinite(*c.casing_pan)) {
    w.command.casing_pan = std::clamp(*c.casing_pan, w.casing_range.x(), w.casing_range.y());
  }
  if (c.depth_view_angle) {
    const double a = std::isfinite(*c.depth_view_angle) ? *c.depth_view_angle : kDepthViewDefault;
    w.depth_request = std::clamp(a, 0.01, kPi / 2);
    w.command.depth_view_angle = w.depth_request;
  }
  w.ApplyControls();
}

const autonomy::CommandFrame& World::last_command() const { return impl_->command; }

autonomy::LidarScan World::ScanLidar() { return impl_->ScanLidar(); }
autonomy::DepthCloud World::ScanDepth(double view_angle) { return impl_->ScanDepth(view_angle); }
void World::set_depth_resolution(int n) { impl_->depth_resolution = std::clamp(n, 2, 256); }
int World::depth_resolution() const { return impl_->depth_resolution; }

void World::set_object_sleeping(bool enabled) {
  impl_->sleeping_enabled = enabled;
  if (!enabled) impl_->WakeAll();
}
bool World::object_sleeping() const { return impl_->sleeping_enabled; }
int World::sleeping_objects() const {
  int n = 0;
  for (const auto& o : impl_->sleepers) n += o.asleep;
  return n;
}

Eigen::Vector3d World::TrueRobotPose() const { return impl_->RobotPose(); }

GroundTruth World::Truth() const {
  const Impl& w = *impl_;
  GroundTruth t;
  t.time = w.data->time;
  t.robot_pose = w.RobotPose();
  t.wall_contacts = w.wall_contacts;
  t.contact_steps = w.contact_steps;
  for (size_t i = 0; i < w.scenario.objects.size(); ++i) {
    const Object& o = w.scenario.objects[i];
    const mjtNum* q = w.data->qpos + w.object_q[i];
    ObjectTruth ot;
    ot.name = o.name;
    ot.shape = o.shape;
    ot.size = o.size;
    ot.position = Eigen::Vector3d(q[0], q[1], q[2]);
    ot.orientation = Eigen::Quaterniond(q[3], q[4], q[5], q[6]).normalized();
    const Eigen::Matrix3d R = ot.orientation.toRotationMatrix();
    const double up = std::min(1.0, std::abs(R(2, 2)));
    ot.tilt = std::acos(up);
    const double lowest =
        o.shape == ObjectShape::kBox
            ? ot.position.z() - (std::abs(R(2, 0)) * o.size.x() + std::abs(R(2, 1)) * o.size.y() + up * o.size.z()) / 2
            : ot.position.z() - (up * o.size.z() + std::sqrt(std::max(0.0, 1 - up * up)) * o.size.x()) / 2;
    for (const Table& table : w.scenario.tables) {
      if ((ot.position.head<2>() - table.center).norm() <= table.radius && lowest > table.height - 0.02 &&
          lowest < table.height + 0.15) {
        ot.on_table = table.name;
      }
    }
    ot.on_floor = ot.on_table.empty() && lowest < 0.02;
    t.objects.push_back(std::move(ot));
  }
  return t;
}

SceneDescription World::Scene() const {
  const mjModel* m = impl_->model.get();
  SceneDescription s;
  for (int b = 0; b < m->nbody; ++b) {
    const char* name = mj_id2name(m, mjOBJ_BODY, b);
    s.body_names.emplace_back(name ? name : (b == 0 ? "world" : "body_" + std::to_string(b)));
  }
  for (int g = 0; g < m->ngeom; ++g) {
    SceneGeom sg;
    const int mat = m->geom_matid[g];
    const float* rgba = mat >= 0 ? m->mat_rgba + 4 * mat : m->geom_rgba + 4 * g;
    if (rgba[3] == 0.0f) continue;  // invisible (collision-only) geoms
    sg.type = m->geom_type[g];
    sg.body = m->geom_bodyid[g];
    sg.size = Vec(m->geom_size + 3 * g);
    sg.position = Vec(m->geom_pos + 3 * g);
    const mjtNum* q = m->geom_quat + 4 * g;
    sg.orientation = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
    sg.rgba = {rgba[0], rgba[1], rgba[2], rgba[3]};
    const char* name = mj_id2name(m, mjOBJ_GEOM, g);
    sg.name = name ? name : "";
    s.geoms.push_back(std::move(sg));
  }
  return s;
}

BodyPoses World::Poses() const {
  const mjModel* m = impl_->model.get();
  const mjData* d = impl_->data.get();
  BodyPoses p;
  p.time = d->time;
  p.positions.reserve(static_cast<size_t>(m->nbody));
  p.orientations.reserve(static_cast<size_t>(m->nbody));
  for (int b = 0; b < m->nbody; ++b) {
    p.positions.emplace_back(Vec(d->xpos + 3 * b).cast<float>());
    const mjtNum* q = d->xquat + 4 * b;
    p.orientations.emplace_back(static_cast<float>(q[0]), static_cast<float>(q[1]), static_cast<float>(q[2]),
                                static_cast<float>(q[3]));
  }
  return p;
}

bool World::diverged() const { return impl_->diverged; }
const std::string& World::divergence_reason() const { return impl_->reason; }
const Scenario& World::scenario() const { return impl_->scenario; }
const mjModel_* World::model() const { return impl_->model.get(); }
const mjData_* World::data() const { return impl_->data.get(); }
mjData_* World::mutable_data() { return impl_->data.get(); }

}  // namespace youbot::sim
