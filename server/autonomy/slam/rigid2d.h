// Rigid2d: a rigid transform (or pose) in the plane, as cartographer::transform::Rigid2d.
//
// A pose of frame B in frame A is the transform that maps points of B into A:
// p_A = R(theta) * p_B + t. Composition a * b applies b first, then a. Angles are in
// radians and kept normalised to (-pi, pi].
#ifndef YOUBOT_SERVER_AUTONOMY_SLAM_RIGID2D_H_
#define YOUBOT_SERVER_AUTONOMY_SLAM_RIGID2D_H_

#include <cmath>
#include <numbers>

#include <Eigen/Core>

namespace youbot::autonomy::slam {

// Wraps an angle into (-pi, pi].
inline double NormalizeAngle(double angle) {
  angle = std::remainder(angle, 2.0 * std::numbers::pi);
  if (angle <= -std::numbers::pi) angle += 2.0 * std::numbers::pi;
  return angle;
}

inline double DegToRad(double degrees) { return degrees * std::numbers::pi / 180.0; }
inline double RadToDeg(double radians) { return radians * 180.0 / std::numbers::pi; }

class Rigid2d {
 public:
  Rigid2d() = default;
  Rigid2d(const Eigen::Vector2d& translation, double rotation)
      : translation_(translation),
        rotation_(NormalizeAngle(rotation)),
        cos_(std::cos(rotation_)),
        sin_(std::sin(rotation_)) {}
  Rigid2d(double x, double y, double rotation) : Rigid2d(Eigen::Vector2d(x, y), rotation) {}

  static Rigid2d Identity() { return Rigid2d(); }
  static Rigid2d Translation(const Eigen::Vector2d& t) { return Rigid2d(t, 0.0); }
  static Rigid2d Rotation(double angle) { return Rigid2d(Eigen::Vector2d::Zero(), angle); }
  // From (x, y, theta).
  static Rigid2d FromVector(const Eigen::Vector3d& v) { return Rigid2d(v.x(), v.y(), v.z()); }

  const Eigen::Vector2d& translation() const { return translation_; }
  double x() const { return translation_.x(); }
  double y() const { return translation_.y(); }
  // The rotation angle in (-pi, pi].
  double rotation() const { return rotation_; }
  double cos() const { return cos_; }
  double sin() const { return sin_; }
  Eigen::Matrix2d RotationMatrix() const {
    Eigen::Matrix2d r;
    r << cos_, -sin_, sin_, cos_;
    return r;
  }
  // (x, y, theta).
  Eigen::Vector3d ToVector() const { return {translation_.x(), translation_.y(), rotation_}; }

  Rigid2d inverse() const {
    const Eigen::Vector2d t(-(cos_ * translation_.x() + sin_ * translation_.y()),
                            -(-sin_ * translation_.x() + cos_ * translation_.y()));
    return Rigid2d(t, -rotation_);
  }

  Rigid2d operator*(const Rigid2d& rhs) const {
    return Rigid2d((*this) * rhs.translation_, rotation_ + rhs.rotation_);
  }

  Eigen::Vector2d operator*(const Eigen::Vector2d& point) const {
    return {cos_ * point.x() - sin_ * point.y() + translation_.x(),
            sin_ * point.x() + cos_ * point.y() + translation_.y()};
  }
  Eigen::Vector2f operator*(const Eigen::Vector2f& point) const {
    return ((*this) * Eigen::Vector2d(point.cast<double>())).cast<float>();
  }

 private:
  Eigen::Vector2d translation_ = Eigen::Vector2d::Zero();
  double rotation_ = 0.0;
  double cos_ = 1.0;
  double sin_ = 0.0;
};

}  // namespace youbot::autonomy::slam

#endif  // YOUBOT_SERVER_AUTONOMY_SLAM_RIGID2D_H_
