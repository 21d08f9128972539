#include "server/autonomy/manipulation/arm_kinematics.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace youbot::autonomy::manipulation {
namespace {

constexpr double kPi = std::numbers::pi;

Eigen::Isometry3d Trans(double x, double y, double z) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(x, y, z);
  return t;
}
Eigen::Isometry3d RotZ(double a) {
  return Eigen::Isometry3d(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()));
}
Eigen::Isometry3d RotY(double a) {
  return Eigen::Isometry3d(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()));
}

}  // namespace

double WrapAngle(double a) {
  a = std::remainder(a, 2 * kPi);
  if (a <= -kPi) a += 2 * kPi;
  return a;
}

const char* ToString(IkStatus status) {
  switch (status) {
    case IkStatus::kOk: return "ok";
    case IkStatus::kOutOfReach: return "out of reach";
    case IkStatus::kJointLimits: return "beyond the joint limits";
  }
  return "unknown";
}

ArmKinematics::ArmKinematics(const ArmGeometry& geometry) : geometry_(geometry) {}

ArmFrames ArmKinematics::Frames(const JointVector& q) const {
  const ArmGeometry& g = geometry_;
  ArmFrames f;
  f.j1 = Trans(g.j1[0], g.j1[1], g.j1[2]) * RotZ(q[0]);
  f.j2 = f.j1 * Trans(g.j2[0], g.j2[1], g.j2[2]) * RotY(q[1]);
  f.j3 = f.j2 * Trans(0, 0, g.l2) * RotY(q[2]);
  f.j4 = f.j3 * Trans(0, 0, g.l3) * RotY(q[3]);
  f.j5 = f.j4 * Trans(g.j5[0], 0, g.j5[1]) * RotZ(q[4]);
  f.grasp = f.j5 * Trans(0, 0, g.grasp_offset);
  return f;
}

double ArmKinematics::Azimuth(const Eigen::Vector3d& p) const {
  const double dx = p.x() - geometry_.j1[0], dy = p.y() - geometry_.j1[1];
  if (std::hypot(dx, dy) < 1e-12) return 0.0;
  return std::atan2(dy, dx);
}

GripperPose ArmKinematics::FrameToPose(const Eigen::Isometry3d& frame) const {
  GripperPose pose;
  pose.position = frame.translation();
  const double azimuth = Azimuth(pose.position);
  const Eigen::Matrix3d r = Eigen::AngleAxisd(-azimuth, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                            frame.linear();
  pose.pitch = std::atan2(r(0, 2), r(2, 2));
  pose.roll = std::atan2(r(1, 0), r(1, 1));
  return pose;
}

Eigen::Isometry3d ArmKinematics::PoseToFrame(const GripperPose& pose) const {
  Eigen::Isometry3d f = RotZ(Azimuth(pose.position)) * RotY(pose.pitch) * RotZ(pose.roll);
  f.translation() = pose.position;
  return f;
}

GripperPose ArmKinematics::Forward(const JointVector& q) const { return FrameToPose(GraspFrame(q)); }

std::vector<IkSolution> ArmKinematics::AllSolutions(const GripperPose& pose, const IkOptions& options) const {
  const ArmGeometry& g = geometry_;
  std::vector<IkSolution> out;
  const Eigen::Vector3d& p = pose.position;
  const double h = std::hypot(p.x() - g.j1[0], p.y() - g.j1[1]);
  const double azimuth = Azimuth(p);
  const double z = p.z() - (g.j1[2] + g.j2[2]);
  const double reach_max = g.l2 + g.l3, reach_min = std::fabs(g.l2 - g.l3);
  const double l4 = g.j5[1] + g.grasp_offset, l4x = g.j5[0];
  for (int flip = 0; flip < 2; ++flip) {
    const double q1 = WrapAngle(azimuth + flip * kPi);
    const double rho = flip ? -h : h;
    const double theta = flip ? -pose.pitch : pose.pitch;
    const double r = rho - g.j2[0];
    // Wrist (j4) in the arm plane: the grasp centre minus the gripper along its axis.
    const double wr = r - l4x * std::cos(theta) - l4 * std::sin(theta);
    const double wz = z + l4x * std::sin(theta) - l4 * std::cos(theta);
    const double d = std::hypot(wr, wz);
    if (d > reach_max + options.reach_tolerance || d < reach_min - options.reach_tolerance) continue;
    const double c3 = std::clamp((d * d - g.l2 * g.l2 - g.l3 * g.l3) / (2 * g.l2 * g.l3), -1.0, 1.0);
    // "Up" normal of the line j2 -> j4 (the one with a positive z component).
    Eigen::Vector2d up(-wz, wr);
    if (up.y() < 0 || (up.y() == 0 && up.x() < 0)) up = -up;
    for (int sign : {1, -1}) {
      const double q3 = sign * std::acos(c3);
      if (sign < 0 && std::fabs(q3) < 1e-12) continue;  // both elbows coincide
      const double q2 = std::atan2(wr, wz) - std::atan2(g.l3 * std::sin(q3), g.l2 + g.l3 * std::cos(q3));
      const double q4 = theta - q2 - q3;
      IkSolution s;
      s.q = {q1, WrapAngle(q2), WrapAngle(q3), WrapAngle(q4), WrapAngle(pose.roll - flip * kPi)};
      s.flipped = flip == 1;
      const Eigen::Vector2d elbow(g.l2 * std::sin(q2), g.l2 * std::cos(q2));
      s.elbow_up = elbow.dot(up) >= 0;
      out.push_back(s);
      if (options.roll_symmetric) {
        IkSolution t = s;
        t.q[4] = WrapAngle(s.q[4] + kPi);
        out.push_back(t);
      }
    }
  }
  return out;
}

IkResult ArmKinematics::Solve(const GripperPose& pose, const std::optional<JointVector>& seed,
                              const IkOptions& options) const {
  IkResult result;
  const std::vector<IkSolution> all = AllSolutions(pose, options);
  if (all.empty()) {
    result.status = IkStatus::kOutOfReach;
    return result;
  }
  const JointVector reference = seed.value_or(JointVector{});
  std::vector<std::pair<double, IkSolution>> ranked;
  for (const IkSolution& s : all) {
    if (!WithinLimits(s.q, options.limit_margin)) continue;
    if (s.flipped && !options.allow_flip) continue;
    if (!s.elbow_up && !options.allow_elbow_down) continue;
    double cost = 0;
    for (int i = 0; i < 5; ++i) {
      const double dq = s.q[i] - reference[i];
      cost += options.seed_weights[i] * dq * dq;
    }
    if (!seed) {
      if (s.flipped) cost += options.flip_penalty;
      if (!s.elbow_up) cost += options.elbow_down_penalty;
    }
    ranked.emplace_back(cost, s);
  }
  if (ranked.empty()) {
    result.status = IkStatus::kJointLimits;
    return result;
  }
  std::stable_sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [cost, s] : ranked) result.solutions.push_back(s);
  result.best = result.solutions.front();
  result.status = IkStatus::kOk;
  return result;
}

bool ArmKinematics::WithinLimits(const JointVector& q, double margin) const {
  for (int i = 0; i < 5; ++i) {
    if (!(q[i] >= geometry_.lower[i] + margin && q[i] <= geometry_.upper[i] - margin)) return false;
  }
  return true;
}

JointVector ArmKinematics::Clamp(const JointVector& q, double margin) const {
  JointVector out;
  for (int i = 0; i < 5; ++i) out[i] = std::clamp(q[i], geometry_.lower[i] + margin, geometry_.upper[i] - margin);
  return out;
}

double ArmKinematics::RollForClosingDirection(const Eigen::Vector3d& position, double pitch,
                                              const Eigen::Vector3d& closing) const {
  const Eigen::Matrix3d r0 = (RotZ(Azimuth(position)) * RotY(pitch)).linear();
  const Eigen::Vector3d axis = r0.col(2);
  const Eigen::Vector3d c = closing - closing.dot(axis) * axis;
  if (c.norm() < 1e-9) return 0.0;
  const Eigen::Vector3d y0 = r0.transpose() * c.normalized();
  const double roll = std::atan2(-y0.x(), y0.y());
  const double other = WrapAngle(roll + kPi);
  return std::fabs(roll) <= std::fabs(other) ? roll : other;
}

}  // namespace youbot::autonomy::manipulation
