// Synthetic depth clouds for perception tests: a ray-cast depth camera on the youBot's
// panning casing looking at a round table with boxes and cylinders on it.
//
// The camera sits where the MJCF puts it: the casing axis at (-0.2, 0, 0) in the base
// frame, the lens 0.034 m along the pan direction and 0.305 m above the floor; it looks
// horizontally along the pan direction with a square field of view. Points come out in the
// base frame, like RobotIO's DepthCloud.
#ifndef YOUBOT_TESTS_UNIT_PERCEPTION_SYNTHETIC_DEPTH_H_
#define YOUBOT_TESTS_UNIT_PERCEPTION_SYNTHETIC_DEPTH_H_

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "server/autonomy/io/robot_io.h"

namespace youbot::autonomy::perception::testing {

struct SceneObject {
  bool cylinder = false;
  Eigen::Vector3d size{0.05, 0.05, 0.1};  // box: full extents; cylinder: (d, d, h)
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // centre, world
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
};

// Rotation from roll, pitch, yaw (MuJoCo/ROS convention: R = Rz(yaw) Ry(pitch) Rx(roll)).
inline Eigen::Matrix3d Rpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

constexpr double kTableHeight = 0.185;
constexpr double kTableRadius = 0.40;

inline SceneObject Standing(bool cylinder, double x, double y, double height, double yaw = 0.0) {
  SceneObject o;
  o.cylinder = cylinder;
  o.size = {0.05, 0.05, height};
  o.position = {x, y, kTableHeight + height / 2};
  o.rotation = Rpy(0, 0, yaw);
  return o;
}

// Lying on its side, long axis along yaw + pi/2 (the scenario generator's convention).
inline SceneObject Lying(bool cylinder, double x, double y, double height, double yaw = 0.0) {
  SceneObject o;
  o.cylinder = cylinder;
  o.size = {0.05, 0.05, height};
  o.position = {x, y, kTableHeight + 0.025};
  o.rotation = Rpy(M_PI / 2, 0, yaw);
  return o;
}

// An object of height h leaning at `theta` onto a standing box `support`, on its side
// facing `beta` (the scenario generator's construction, 3 mm gap at the foot).
inline SceneObject Leaning(bool cylinder, const SceneObject& support, double beta, double h, double theta) {
  const double w = 0.05;
  const Eigen::Vector2d out(std::cos(beta), std::sin(beta));
  const Eigen::Vector2d face = support.position.head<2>() + (support.size.x() / 2) * out;
  const Eigen::Vector2d pivot = face + (0.003 + h * std::sin(theta)) * out;
  const Eigen::Vector2d c = pivot + (w / 2 * std::cos(theta) - h / 2 * std::sin(theta)) * out;
  SceneObject o;
  o.cylinder = cylinder;
  o.size = {w, w, h};
  o.position = {c.x(), c.y(), kTableHeight + w / 2 * std::sin(theta) + h / 2 * std::cos(theta)};
  o.rotation = Rpy(0, theta, beta + M_PI);
  return o;
}

struct Scene {
  Eigen::Vector2d table_center = Eigen::Vector2d::Zero();
  double table_radius = kTableRadius;
  double table_height = kTableHeight;
  bool has_table = true;
  std::vector<SceneObject> objects;
};

struct CameraOptions {
  int pixels = 128;           // per side
  double view_angle = M_PI / 4;
  double noise = 0.002;       // m along the ray
  double max_range = 5.0;
  uint32_t seed = 1;
};

namespace detail {

inline double RayBox(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const SceneObject& b) {
  const Eigen::Vector3d lo = b.rotation.transpose() * (o - b.position);
  const Eigen::Vector3d ld = b.rotation.transpose() * d;
  const Eigen::Vector3d half = b.size / 2;
  double t0 = -std::numeric_limits<double>::infinity(), t1 = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    if (std::abs(ld(i)) < 1e-12) {
      if (std::abs(lo(i)) > half(i)) return std::numeric_limits<double>::infinity();
      continue;
    }
    double a = (-half(i) - lo(i)) / ld(i), c = (half(i) - lo(i)) / ld(i);
    if (a > c) std::swap(a, c);
    t0 = std::max(t0, a);
    t1 = std::min(t1, c);
  }
  if (t0 > t1 || t1 < 1e-6) return std::numeric_limits<double>::infinity();
  return t0 > 1e-6 ? t0 : std::numeric_limits<double>::infinity();
}

// Finite cylinder along the local z axis.
inline double RayCylinder(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& c,
                          const Eigen::Matrix3d& rot, double r, double half_h) {
  const Eigen::Vector3d lo = rot.transpose() * (o - c);
  const Eigen::Vector3d ld = rot.transpose() * d;
  double best = std::numeric_limits<double>::infinity();
  const double a = ld.x() * ld.x() + ld.y() * ld.y();
  if (a > 1e-12) {
    const double b = lo.x() * ld.x() + lo.y() * ld.y();
    const double cc = lo.x() * lo.x() + lo.y() * lo.y() - r * r;
    const double disc = b * b - a * cc;
    if (disc >= 0) {
      const double t = (-b - std::sqrt(disc)) / a;
      if (t > 1e-6 && std::abs(lo.z() + t * ld.z()) <= half_h) best = t;
    }
  }
  if (std::abs(ld.z()) > 1e-12) {
    for (double zc : {-half_h, half_h}) {
      const double t = (zc - lo.z()) / ld.z();
      if (t > 1e-6 && t < best) {
        const Eigen::Vector3d p = lo + t * ld;
        if (p.x() * p.x() + p.y() * p.y() <= r * r) best = t;
      }
    }
  }
  return best;
}

}  // namespace detail

// Depth cloud seen by a robot at `robot_pose` (x, y, yaw, world frame) with the casing at
// `pan` (rad, base frame). Points in the base frame.
inline DepthCloud RenderDepth(const Scene& scene, const Eigen::Vector3d& robot_pose, double pan,
                              const CameraOptions& cam = {}) {
  DepthCloud cloud;
  cloud.pan = pan;
  cloud.view_angle = cam.view_angle;
  const Eigen::Vector3d lens_base(-0.2 + 0.034 * std::cos(pan), 0.034 * std::sin(pan), 0.305);
  cloud.sensor_origin = lens_base;
  const Eigen::Matrix3d r_wb = Rpy(0, 0, robot_pose.z());
  const Eigen::Vector3d t_wb(robot_pose.x(), robot_pose.y(), 0);
  const Eigen::Vector3d o = r_wb * lens_base + t_wb;
  const Eigen::Matrix3d r_cam = Rpy(0, 0, robot_pose.z() + pan);
  std::mt19937 rng(cam.seed);
  std::normal_distribution<double> noise(0.0, cam.noise);
  const double k = std::tan(cam.view_angle / 2);
  for (int j = 0; j < cam.pixels; ++j) {
    for (int i = 0; i < cam.pixels; ++i) {
      const Eigen::Vector3d dir_cam(1.0, k * (1 - 2 * (i + 0.5) / cam.pixels), k * (1 - 2 * (j + 0.5) / cam.pixels));
      const Eigen::Vector3d d = (r_cam * dir_cam).normalized();
      double t = std::numeric_limits<double>::infinity();
      if (d.z() < 0) t = -o.z() / d.z();  // floor
      if (scene.has_table) {
        const Eigen::Vector3d tc(scene.table_center.x(), scene.table_center.y(), scene.table_height / 2);
        t = std::min(t, detail::RayCylinder(o, d, tc, Eigen::Matrix3d::Identity(), scene.table_radius,
                                            scene.table_height / 2));
      }
      for (const SceneObject& ob : scene.objects) {
        t = std::min(t, ob.cylinder ? detail::RayCylinder(o, d, ob.position, ob.rotation, ob.size.x() / 2,
                                                         ob.size.z() / 2)
                                    : detail::RayBox(o, d, ob));
      }
      if (!(t < cam.max_range)) continue;
      t += noise(rng);
      const Eigen::Vector3d p_world = o + t * d;
      const Eigen::Vector3d p_base = r_wb.transpose() * (p_world - t_wb);
      cloud.points.push_back(p_base.cast<float>());
    }
  }
  return cloud;
}

// A robot pose on a circle of `distance` around the table centre, facing it.
inline Eigen::Vector3d FacingPose(const Eigen::Vector2d& center, double distance, double bearing) {
  const Eigen::Vector2d p = center + distance * Eigen::Vector2d(std::cos(bearing), std::sin(bearing));
  return {p.x(), p.y(), bearing + M_PI};
}

}  // namespace youbot::autonomy::perception::testing

#endif  // YOUBOT_TESTS_UNIT_PERCEPTION_SYNTHETIC_DEPTH_H_
