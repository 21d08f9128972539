// Base velocity limits: wheel speed (mecanum), speed, acceleration.
//
// A mecanum wheel's rim speed is |vx| + |vy| + (lx + ly)|wz| at most (from the inverse
// kinematics), so the reachable body velocities form a diamond: 0.8 m/s straight ahead or
// sideways, 0.57 m/s diagonally. Scaling keeps the command's direction.
#ifndef YOUBOT_SERVER_AUTONOMY_CONTROL_VELOCITY_LIMITS_H_
#define YOUBOT_SERVER_AUTONOMY_CONTROL_VELOCITY_LIMITS_H_

#include <nlohmann/json.hpp>

#include "server/autonomy/io/robot_io.h"

namespace youbot::autonomy::control {

struct VelocityLimits {
  double max_speed = 0.8;             // m/s, |(vx, vy)|
  double max_wheel_speed = 0.8;       // m/s at the wheel rim
  double wheel_lever = 0.385;         // m, lx + ly
  double max_acceleration = 1.0;      // m/s^2, |d(vx, vy)/dt|
  double max_yaw_rate = 1.5;          // rad/s
  double max_yaw_acceleration = 3.0;  // rad/s^2
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(VelocityLimits, max_speed, max_wheel_speed, wheel_lever,
                                                max_acceleration, max_yaw_rate, max_yaw_acceleration)

// Scales the whole command so no wheel exceeds max_wheel_speed.
BaseVelocity LimitWheelSpeed(const BaseVelocity& v, const VelocityLimits& limits);
// Clamps speed and yaw rate, then the change from `previous` over dt, then fits the wheel
// rims: the turn yields first, then the translation along its step from `previous`, so the
// acceleration limits hold as long as `previous` was within the rims.
BaseVelocity LimitVelocity(const BaseVelocity& desired, const BaseVelocity& previous, double dt,
                           const VelocityLimits& limits);

}  // namespace youbot::autonomy::control

#endif  // YOUBOT_SERVER_AUTONOMY_CONTROL_VELOCITY_LIMITS_H_
