// Arm motions as time-stamped joint trajectories, checked against simple obstacles.
//
//   * Cartesian moves (approach, lift, place): the grasp centre goes along a straight line
//     while pitch and roll are interpolated, with a smoothstep timing law; every sample is
//     solved with the analytic IK seeded by the previous one, so the branch (flip, elbow)
//     cannot switch mid-move (a jump larger than max_joint_step is reported).
//   * Joint-space moves: straight in joint space when collision free; otherwise through a
//     retract pose (j2..j4 of `retract`, keeping j1 and j5), turning j1 only while
//     retracted. Holding an object, the retract keeps each end's gripper pitch (j2 + j3 + j4)
//     so the object stays as it was held (the straight-up retract turns a top-down grasp
//     upside down), and the held object keeps `held_margin` from tables and boxes.
//   * Collision model: the links as chains of spheres along j2-j3, j3-j4, j4-j5, the palm and
//     the (open) finger pads as corner and centre points of their boxes, and an optional
//     held object (a box in the grasp frame) as its corners. Obstacles: boxes (the robot's
//     own base, deck, mount plate, lidar, mast and casing), tables (solid vertical
//     cylinders) and the floor, all in the base frame. The held object is checked only in
//     joint-space moves (at the start of a lift it rests on the table).
// Durations follow per-joint speed limits; the peak speed of a smoothstep is 1.5x its mean.
#ifndef YOUBOT_SERVER_AUTONOMY_MANIPULATION_ARM_MOTION_H_
#define YOUBOT_SERVER_AUTONOMY_MANIPULATION_ARM_MOTION_H_

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "server/autonomy/manipulation/arm_kinematics.h"

namespace youbot::autonomy::manipulation {

// A box obstacle in the base frame, turned by yaw about z.
struct ObstacleBox {
  std::string name;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d half = Eigen::Vector3d::Zero();
  double yaw = 0.0;
};

// A round table: a solid cylinder from the floor to `height`, base frame.
struct TableObstacle {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double radius = 0.4;
  double height = 0.185;
};

struct ArmWorld {
  std::vector<ObstacleBox> robot;   // the robot's own body (default: RobotBody())
  std::vector<ObstacleBox> boxes;   // anything else
  std::vector<TableObstacle> tables;
  double floor_z = 0.0;
  bool gripper_closed = false;      // the pads modelled closed (a push) instead of fully open
};

// The youBot's body below and around the arm (sim/models/youbot.xml geometry).
std::vector<ObstacleBox> RobotBody();

// An object held in the gripper: a box in the grasp-centre frame.
struct HeldObject {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d half = Eigen::Vector3d::Constant(0.025);
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
};

struct MotionOptions {
  JointVector joint_speed = {0.8, 0.8, 1.0, 1.2, 1.5};  // rad/s, mean speed of a move
  double linear_speed = 0.08;       // m/s, mean speed of a Cartesian move
  double angular_speed = 0.6;       // rad/s, pitch and roll in a Cartesian move
  double min_duration = 0.4;        // s
  double dt = 0.05;                 // s between trajectory samples (one control tick)
  double max_joint_step = 0.25;     // rad between Cartesian samples before it counts as a branch jump
  double check_step = 0.03;         // rad, largest joint change between collision checks
  JointVector retract = {0.0, 0.0, 0.0, 0.0, 0.0};  // j2..j4 used as the retract pose
  // Holding an object: j2 values of the pitch-keeping retract, tried in order (j3 = 0 or
  // j4 at its limit minus limit_margin, so the forearm is as upright as the pitch allows).
  std::vector<double> held_retract_j2 = {0.0, -0.3, 0.3};
  double held_retract_margin = 0.05;  // rad kept from j3's and j4's limits there
  // Collision model.
  double link_radius = 0.035;       // m, spheres along the links
  double sphere_step = 0.02;        // m between spheres
  double robot_margin = 0.015;      // m kept from the robot's own body
  double table_margin = 0.005;      // m kept from tables and boxes
  // m kept between a held object and tables or boxes in joint moves: the arm does not
  // follow a joint move exactly under load, and a held box swung in 5 mm above the
  // planned clearance caught the rim of the target table and tilted 30 deg in the gripper.
  double held_margin = 0.03;
  double floor_margin = 0.02;       // m
  IkOptions ik;                     // IK for Cartesian waypoints
  // The empty gripper is symmetric under a half turn of the roll: Cartesian moves without an
  // IK override may end at roll + pi.
  bool symmetric_gripper = true;
};

struct JointTrajectory {
  std::vector<double> times;        // s from the start, increasing, first 0
  std::vector<JointVector> points;

  bool empty() const { return points.empty(); }
  double duration() const { return times.empty() ? 0.0 : times.back(); }
  // Linear interpolation between samples, held at the ends.
  JointVector Sample(double t) const;
  // Appends `next` after this one (its first sample replaces the current last one).
  void Append(const JointTrajectory& next);
};

struct MotionResult {
  bool ok = false;
  std::string error;               // what failed, when !ok
  JointTrajectory trajectory;
};

class ArmMotionPlanner {
 public:
  explicit ArmMotionPlanner(const ArmKinematics& kinematics, const MotionOptions& options = {});

  const MotionOptions& options() const { return options_; }
  const ArmKinematics& kinematics() const { return kinematics_; }

  // The points of the collision model at q (base frame) with their radii.
  struct Probe {
    Eigen::Vector3d point;
    double radius;
    bool arm_link;  // false for the gripper and the held object
    bool held = false;  // a point of the held object
  };
  std::vector<Probe> Probes(const JointVector& q, const std::optional<HeldObject>& held = std::nullopt,
                            bool gripper_closed = false) const;
  // The name of what q collides with, or nothing when it is free.
  std::optional<std::string> Collision(const JointVector& q, const ArmWorld& world,
                                       const std::optional<HeldObject>& held = std::nullopt) const;

  MotionResult JointMove(const JointVector& from, const JointVector& to, const ArmWorld& world,
                         const std::optional<HeldObject>& held = std::nullopt) const;
  // `ik` overrides options().ik, e.g. without roll symmetry while an object is held (turning
  // the gripper by a half turn turns the object too).
  MotionResult CartesianMove(const JointVector& from, const GripperPose& to, const ArmWorld& world,
                             const std::optional<IkOptions>& ik = std::nullopt) const;

 private:
  // Straight joint-space segment, checked (the held object with held_margin); empty error
  // when free.
  MotionResult Segment(const JointVector& from, const JointVector& to, const ArmWorld& world,
                       const std::optional<HeldObject>& held) const;
  std::optional<std::string> CollisionWithin(const JointVector& q, const ArmWorld& world,
                                             const std::optional<HeldObject>& held, double held_margin) const;
  // The pitch-keeping retract pose above q with j2 = `j2` (nothing when j3 would leave its
  // limits).
  std::optional<JointVector> HeldRetract(const JointVector& q, double j2) const;

  ArmKinematics kinematics_;
  MotionOptions options_;
};

double SmoothStep(double s);

}  // namespace youbot::autonomy::manipulation

#endif  // YOUBOT_SERVER_AUTONOMY_MANIPULATION_ARM_MOTION_H_
