// RobotIO: everything the autonomy may know about the robot, and everything it may do.
//
// The autonomy sees the robot only through this interface: sensor readings in,
// commands out. It never sees simulator ground truth. Implementations: the MuJoCo
// sim (sim/sim_robot_io.h) and, in tests, synthetic fakes.
//
// Frames: the base frame has x forward, y left, z up, origin at the base centre on
// the floor. All units SI, angles in radians, times in seconds of sim time.
#ifndef YOUBOT_SERVER_AUTONOMY_IO_ROBOT_IO_H_
#define YOUBOT_SERVER_AUTONOMY_IO_ROBOT_IO_H_

#include <array>
#include <optional>
#include <vector>

#include <Eigen/Core>

namespace youbot::autonomy {

// A planar scan from the Hokuyo. ranges[i] is along angle_min + i * angle_increment in
// the laser frame; a value >= range_max means no hit within range.
struct LidarScan {
  double stamp = 0.0;
  double angle_min = 0.0;
  double angle_increment = 0.0;
  double range_max = 5.0;
  std::vector<float> ranges;
  Eigen::Vector3d mount = Eigen::Vector3d::Zero();  // (x, y, yaw) of the laser in the base frame
};

// Cumulative wheel angles (rad), order: front-left, front-right, rear-left, rear-right.
// A positive angle rolls the wheel forward.
struct WheelEncoders {
  double stamp = 0.0;
  std::array<double, 4> angles{};
};

// Arm joint angles j1..j5 (rad) and the two finger positions (m, each from closed).
struct ArmState {
  std::array<double, 5> joints{};
  std::array<double, 2> fingers{};
  double gripper_opening = 0.0;  // m between the finger pads
};

// A depth scan from the xyz sensor: points in the base frame, taken with the casing at
// `pan` and a square view of `view_angle`.
struct DepthCloud {
  double stamp = 0.0;
  double pan = 0.0;
  double view_angle = 0.0;
  Eigen::Vector3d sensor_origin = Eigen::Vector3d::Zero();  // in the base frame
  std::vector<Eigen::Vector3f> points;
};

// Absolute localization, present only as the localization mode allows.
struct GpsReading {
  double stamp = 0.0;
  std::optional<Eigen::Vector2d> position;  // m, world frame
  std::optional<double> yaw;                // rad, world frame
};

// What the robot's sensors report at one autonomy tick.
struct SensorFrame {
  double time = 0.0;
  WheelEncoders wheels;
  std::optional<LidarScan> scan;   // a new scan, when one was taken this tick
  ArmState arm;
  double casing_pan = 0.0;
  std::optional<DepthCloud> depth; // the result of the last depth request, once
  GpsReading gps;
};

// Base velocity in the base frame: forward (m/s), lateral to the left (m/s), yaw rate (rad/s).
struct BaseVelocity {
  double forward = 0.0;
  double lateral = 0.0;
  double yaw_rate = 0.0;
};

// What the autonomy asks of the robot at one tick. Unset fields keep their last value.
struct CommandFrame {
  BaseVelocity base;
  std::optional<std::array<double, 5>> arm_targets;
  std::optional<bool> gripper_closed;
  std::optional<double> casing_pan;
  std::optional<double> depth_view_angle;  // request a depth scan at this view angle
};

// The robot as the autonomy sees it.
class RobotIO {
 public:
  virtual ~RobotIO() = default;
  // Returns the sensor readings of the current tick.
  virtual const SensorFrame& Sensors() const = 0;
  // Sends commands; they take effect on the next physics step.
  virtual void Command(const CommandFrame& command) = 0;
};

}  // namespace youbot::autonomy

#endif  // YOUBOT_SERVER_AUTONOMY_IO_ROBOT_IO_H_
