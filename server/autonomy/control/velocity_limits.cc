#include "server/autonomy/control/velocity_limits.h"

#include <algorithm>
#include <cmath>

namespace youbot::autonomy::control {

BaseVelocity LimitWheelSpeed(const BaseVelocity& v, const VelocityLimits& limits) {
  const double rim = std::abs(v.forward) + std::abs(v.lateral) + limits.wheel_lever * std::abs(v.yaw_rate);
  if (rim <= limits.max_wheel_speed || rim <= 0.0) return v;
  const double k = limits.max_wheel_speed / rim;
  return {v.forward * k, v.lateral * k, v.yaw_rate * k};
}

BaseVelocity LimitVelocity(const BaseVelocity& desired, const BaseVelocity& previous, double dt,
                           const VelocityLimits& limits) {
  const BaseVelocity wanted = LimitWheelSpeed(desired, limits);
  Eigen::Vector2d v(wanted.forward, wanted.lateral);
  if (v.norm() > limits.max_speed) v *= limits.max_speed / v.norm();
  const Eigen::Vector2d p(previous.forward, previous.lateral);
  const Eigen::Vector2d dv = v - p;
  const double max_dv = limits.max_acceleration * dt;
  if (dv.norm() > max_dv) v = p + dv * (max_dv / dv.norm());
  double w = std::clamp(wanted.yaw_rate, -limits.max_yaw_rate, limits.max_yaw_rate);
  const double max_dw = limits.max_yaw_acceleration * dt;
  w = std::clamp(w, previous.yaw_rate - max_dw, previous.yaw_rate + max_dw);
  return LimitWheelSpeed({v.x(), v.y(), w}, limits);
}

}  // namespace youbot::autonomy::control
