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

namespace {

double RimSpeed(const Eigen::Vector2d& v, double yaw_rate, const VelocityLimits& limits) {
  return std::abs(v.x()) + std::abs(v.y()) + limits.wheel_lever * std::abs(yaw_rate);
}

// The yaw rate in [low, high] nearest zero.
double NearestZero(double low, double high) { return std::clamp(0.0, low, high); }

}  // namespace

BaseVelocity LimitVelocity(const BaseVelocity& desired, const BaseVelocity& previous, double dt,
                           const VelocityLimits& limits) {
  const BaseVelocity wanted = LimitWheelSpeed(desired, limits);
  Eigen::Vector2d v(wanted.forward, wanted.lateral);
  if (v.norm() > limits.max_speed) v *= limits.max_speed / v.norm();
  const Eigen::Vector2d p(previous.forward, previous.lateral);
  const Eigen::Vector2d dv = v - p;
  const double max_dv = limits.max_acceleration * dt;
  if (dv.norm() > max_dv) v = p + dv * (max_dv / dv.norm());
  const double max_dw = limits.max_yaw_acceleration * dt;
  const double w_low = std::max(-limits.max_yaw_rate, previous.yaw_rate - max_dw);
  const double w_high = std::min(limits.max_yaw_rate, previous.yaw_rate + max_dw);
  double w = std::clamp(wanted.yaw_rate, w_low, w_high);
  if (RimSpeed(v, w, limits) <= limits.max_wheel_speed) return {v.x(), v.y(), w};

  // The rims cannot take both. The turn gets what the translation leaves, down to the
  // least yaw rate its deceleration allows.
  const double w_min = NearestZero(w_low, w_high);
  const double room = (limits.max_wheel_speed - RimSpeed(v, 0.0, limits)) / limits.wheel_lever;
  if (room >= std::abs(w_min)) return {v.x(), v.y(), std::clamp(w, -room, room)};
  // Then the translation gives way, along its step from `previous` so that the step
  // stays within the acceleration limit.
  w = w_min;
  const double translation_room = limits.max_wheel_speed - limits.wheel_lever * std::abs(w);
  if (RimSpeed(p, 0.0, limits) > translation_room) return LimitWheelSpeed({v.x(), v.y(), w}, limits);
  double fits = 0.0, exceeds = 1.0;
  for (int i = 0; i < 30; ++i) {
    const double t = 0.5 * (fits + exceeds);
    (RimSpeed(p + t * (v - p), 0.0, limits) <= translation_room ? fits : exceeds) = t;
  }
  v = p + fits * (v - p);
  return {v.x(), v.y(), w};
}

}  // namespace youbot::autonomy::control
