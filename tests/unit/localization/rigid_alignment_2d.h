// AlignRigid2D: the one rigid transform (x, y, yaw) that best maps 2D points `from` onto
// `to` in the least-squares sense (Horn 1987 / Umeyama 1991 without scale): centre both
// sets, take the rotation from the cross-covariance (atan2 of its antisymmetric over its
// symmetric part), then the translation between the rotated centroids. Issue 4 scores an
// estimated trajectory after one such alignment onto the true one; the tables are scored
// through the same transform fit on the robot's trajectory.
#ifndef YOUBOT_TESTS_UNIT_LOCALIZATION_RIGID_ALIGNMENT_2D_H_
#define YOUBOT_TESTS_UNIT_LOCALIZATION_RIGID_ALIGNMENT_2D_H_

#include <cmath>
#include <vector>

#include <Eigen/Geometry>

namespace youbot::test {

// Identity for fewer than two pairs. `from` and `to` are index-aligned.
inline Eigen::Vector3d AlignRigid2D(const std::vector<Eigen::Vector2d>& from, const std::vector<Eigen::Vector2d>& to) {
  const size_t n = std::min(from.size(), to.size());
  if (n < 2) return Eigen::Vector3d::Zero();
  Eigen::Vector2d mf = Eigen::Vector2d::Zero(), mt = Eigen::Vector2d::Zero();
  for (size_t i = 0; i < n; ++i) {
    mf += from[i];
    mt += to[i];
  }
  mf /= static_cast<double>(n);
  mt /= static_cast<double>(n);
  double sxx = 0.0, sxy = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d a = from[i] - mf, b = to[i] - mt;
    sxx += a.dot(b);
    sxy += a.x() * b.y() - a.y() * b.x();
  }
  const double yaw = std::atan2(sxy, sxx);
  const Eigen::Vector2d t = mt - Eigen::Rotation2Dd(yaw) * mf;
  return {t.x(), t.y(), yaw};
}

// `p` through the transform (x, y, yaw).
inline Eigen::Vector2d ApplyRigid2D(const Eigen::Vector3d& transform, const Eigen::Vector2d& p) {
  return transform.head<2>() + Eigen::Rotation2Dd(transform.z()) * p;
}

}  // namespace youbot::test

#endif  // YOUBOT_TESTS_UNIT_LOCALIZATION_RIGID_ALIGNMENT_2D_H_
