// Angle helpers shared by the path follower and the safety layer.
#ifndef YOUBOT_SERVER_AUTONOMY_CONTROL_ANGLE_H_
#define YOUBOT_SERVER_AUTONOMY_CONTROL_ANGLE_H_

#include <cmath>
#include <numbers>

namespace youbot::autonomy::control {

// `a` (rad) wrapped into [-pi, pi).
inline double WrapAngle(double a) {
  a = std::fmod(a + std::numbers::pi, 2.0 * std::numbers::pi);
  if (a < 0) a += 2.0 * std::numbers::pi;
  return a - std::numbers::pi;
}

}  // namespace youbot::autonomy::control

#endif  // YOUBOT_SERVER_AUTONOMY_CONTROL_ANGLE_H_
