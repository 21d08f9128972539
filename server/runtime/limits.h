// limits: the command ranges the API accepts (DESIGN.md facts and robot.proto).
#ifndef YOUBOT_SERVER_RUNTIME_LIMITS_H_
#define YOUBOT_SERVER_RUNTIME_LIMITS_H_

#include <array>
#include <cmath>

namespace youbot::server::limits {

inline constexpr double kMaxLinearSpeed = 0.8;  // m/s, |forward| and |lateral|
inline constexpr double kMaxYawRate = 2.0;      // rad/s
inline constexpr double kMaxSimSpeed = 1000.0;  // real-time factor
inline constexpr double kMaxCasingPan = M_PI;   // rad
inline constexpr double kDeg = M_PI / 180.0;
// Arm joint limits j1..j5, rad.
inline constexpr std::array<double, 5> kArmMin{-169 * kDeg, -65 * kDeg, -146 * kDeg,
                                               -102.5 * kDeg, -167.5 * kDeg};
inline constexpr std::array<double, 5> kArmMax{169 * kDeg, 90 * kDeg, 151 * kDeg,
                                               102.5 * kDeg, 167.5 * kDeg};
inline constexpr double kDeadmanTimeout = 0.5;  // s of wall time

}  // namespace youbot::server::limits

#endif  // YOUBOT_SERVER_RUNTIME_LIMITS_H_
