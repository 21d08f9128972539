// Kinematics of the youBot's 5-DOF arm: base yaw j1, a planar 3R chain j2..j4 (all pitch
// about the same horizontal axis) and the wrist roll j5.
//
// Forward kinematics chains the joint frames of the model (translations from DESIGN.md,
// j1 and j5 about z, j2..j4 about y; zero pose = arm straight up, positive pitch leans
// forward). Inverse kinematics is closed form (the classic decomposition for
// 5-DOF arms with a yaw base and a planar pitch chain, e.g. the youBot/KDL analytic solver):
//   1. j1 aims the arm plane at the target (or away from it: the "flipped" branch, where the
//      chain leans back over its own axis);
//   2. the wrist point (j4) is the target minus the gripper's length along the approach
//      direction, in the arm plane;
//   3. j2, j3 from the law of cosines on the two links j2-j3-j4 (elbow up or down);
//   4. j4 makes up the approach pitch, j5 is the wrist roll (shifted by pi on the flipped
//      branch so the gripper has the same orientation in space).
// Up to four solutions; those inside the joint limits are ranked by distance to a seed and
// branch preferences.
//
// Frames: the base frame (x forward, y left, z up, origin on the floor under the base
// centre). A gripper pose is the grasp centre (between the finger pads) plus the approach
// pitch and the wrist roll, both measured in the vertical plane through the j1 axis and the
// grasp centre: pitch is the angle of the gripper axis from straight up, positive leaning
// away from the j1 axis (pi/2 = horizontal outward, pi = straight down); roll is about the
// gripper axis, 0 when the fingers close across the arm plane. The full orientation is
// Rz(azimuth) * Ry(pitch) * Rz(roll).
#ifndef YOUBOT_SERVER_AUTONOMY_MANIPULATION_ARM_KINEMATICS_H_
#define YOUBOT_SERVER_AUTONOMY_MANIPULATION_ARM_KINEMATICS_H_

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace youbot::autonomy::manipulation {

using JointVector = std::array<double, 5>;

// The arm's geometry and limits (DESIGN.md facts; offsets in the parent joint's frame).
struct ArmGeometry {
  // j1 axis position in the base frame: arm mount (0.143, 0, 0.046) above the base box
  // centre (0.084 above the floor) plus the j1 offset (0.024, 0, 0.096).
  std::array<double, 3> j1 = {0.167, 0.0, 0.226};
  std::array<double, 3> j2 = {0.033, 0.0, 0.019};   // from j1
  double l2 = 0.155;                                // j2 -> j3 along the link
  double l3 = 0.135;                                // j3 -> j4
  std::array<double, 2> j5 = {-0.002, 0.130};       // from j4: (link x, link z)
  double grasp_offset = 0.0575;                     // j5 -> grasp centre along the gripper axis
  JointVector lower = {-2.94961, -1.13446, -2.54818, -1.78896, -2.92343};  // rad
  JointVector upper = {2.94961, 1.5708, 2.63545, 1.78896, 2.92343};        // rad
};

// Position of the grasp centre plus approach pitch and wrist roll (see the header comment).
struct GripperPose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // m, base frame
  double pitch = 0.0;                                  // rad
  double roll = 0.0;                                   // rad
};

// Every joint frame of one configuration, base frame.
struct ArmFrames {
  Eigen::Isometry3d j1, j2, j3, j4, j5, grasp;
};

enum class IkStatus { kOk, kOutOfReach, kJointLimits };
const char* ToString(IkStatus status);

struct IkSolution {
  JointVector q{};
  bool flipped = false;     // j1 points away from the target, the chain leans back
  bool elbow_up = true;     // j3 above the line j2 -> j4
};

struct IkOptions {
  double limit_margin = 0.0;   // rad kept from every joint limit
  // The gripper is symmetric under a half turn about its axis: also accept roll + pi.
  bool roll_symmetric = false;
  bool allow_flip = true;
  bool allow_elbow_down = true;
  // Ranking: weighted squared joint distance to the seed (the zero pose without one); the
  // branch penalties apply only without a seed.
  JointVector seed_weights = {2.0, 1.0, 1.0, 1.0, 0.5};
  double flip_penalty = 4.0;
  double elbow_down_penalty = 1.0;
  double reach_tolerance = 1e-9;  // m, how far beyond the links' reach still counts as reached
};

struct IkResult {
  IkStatus status = IkStatus::kOutOfReach;
  IkSolution best;                      // valid when status == kOk
  std::vector<IkSolution> solutions;    // all within limits, best first
};

class ArmKinematics {
 public:
  explicit ArmKinematics(const ArmGeometry& geometry = {});

  const ArmGeometry& geometry() const { return geometry_; }

  ArmFrames Frames(const JointVector& q) const;
  Eigen::Isometry3d GraspFrame(const JointVector& q) const { return Frames(q).grasp; }
  GripperPose Forward(const JointVector& q) const;
  // Pose convention applied to a grasp-centre frame (inverse of PoseToFrame).
  GripperPose FrameToPose(const Eigen::Isometry3d& frame) const;
  Eigen::Isometry3d PoseToFrame(const GripperPose& pose) const;

  // Every solution (inside or outside the limits), unranked. Empty when out of reach.
  std::vector<IkSolution> AllSolutions(const GripperPose& pose, const IkOptions& options = {}) const;
  // Solutions inside the limits, ranked; status says why there is none.
  IkResult Solve(const GripperPose& pose, const std::optional<JointVector>& seed = std::nullopt,
                 const IkOptions& options = {}) const;

  bool WithinLimits(const JointVector& q, double margin = 0.0) const;
  // Clamps every joint into its limits (minus margin).
  JointVector Clamp(const JointVector& q, double margin = 0.0) const;

  // The azimuth of a base-frame point seen from the j1 axis (the arm plane of the
  // unflipped branch).
  double Azimuth(const Eigen::Vector3d& p) const;
  // The roll that makes the fingers close along `closing` (base frame; projected onto the
  // plane normal to the gripper axis) for a grasp at `position` with `pitch`. Of the two
  // rolls (fingers are symmetric) the one of smaller magnitude.
  double RollForClosingDirection(const Eigen::Vector3d& position, double pitch, const Eigen::Vector3d& closing) const;

 private:
  ArmGeometry geometry_;
};

// Wraps an angle into (-pi, pi].
double WrapAngle(double a);

}  // namespace youbot::autonomy::manipulation

#endif  // YOUBOT_SERVER_AUTONOMY_MANIPULATION_ARM_KINEMATICS_H_
