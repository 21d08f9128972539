// Planar rigid transforms as (x, y, yaw) vectors: composition, inverse, point mapping.
#ifndef YOUBOT_SERVER_AUTONOMY_LOCALIZATION_POSE_2D_H_
#define YOUBOT_SERVER_AUTONOMY_LOCALIZATION_POSE_2D_H_

#include <cmath>
#include <numbers>

#include <Eigen/Core>

namespace youbot::autonomy::localization {

inline double NormalizeAngle(double a) {
  a = std::fmod(a + std::numbers::pi, 2.0 * std::numbers::pi);
  if (a < 0) a += 2.0 * std::numbers::pi;
  return a - std::numbers::pi;
}

// a * b: the pose b, given in frame a, expressed in a's parent frame.
inline Eigen::Vector3d Compose(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double c = std::cos(a.z());
  const double s = std::sin(a.z());
  return {a.x() + c * b.x() - s * b.y(), a.y() + s * b.x() + c * b.y(), NormalizeAngle(a.z() + b.z())};
}

inline Eigen::Vector3d Inverse(const Eigen::Vector3d& a) {
  const double c = std::cos(a.z());
  const double s = std::sin(a.z());
  return {-c * a.x() - s * a.y(), s * a.x() - c * a.y(), NormalizeAngle(-a.z())};
}

// a^-1 * b: the pose b expressed in frame a.
inline Eigen::Vector3d Between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return Compose(Inverse(a), b); }

inline Eigen::Vector2d TransformPoint(const Eigen::Vector3d& pose, const Eigen::Vector2d& p) {
  const double c = std::cos(pose.z());
  const double s = std::sin(pose.z());
  return {pose.x() + c * p.x() - s * p.y(), pose.y() + s * p.x() + c * p.y()};
}

// The SE(2) exponential: the pose reached by moving with constant body twist
// (vx, vy, wz) for unit time.
inline Eigen::Vector3d ExpTwist(const Eigen::Vector3d& twist) {
  const double w = twist.z();
  double a, b;  // sin(w)/w and (1 - cos(w))/w
  if (std::abs(w) < 1e-9) {
    a = 1.0 - w * w / 6.0;
    b = w / 2.0;
  } else {
    a = std::sin(w) / w;
    b = (1.0 - std::cos(w)) / w;
  }
  return {a * twist.x() - b * twist.y(), b * twist.x() + a * twist.y(), w};
}

}  // namespace youbot::autonomy::localization

#endif  // YOUBOT_SERVER_AUTONOMY_LOCALIZATION_POSE_2D_H_
