// Grasp, placement and docking geometry for table-top objects, from perceived estimates.
//
//   * Docking: the base stands side-on to a round table (the table on its left), at a set
//     distance from the table centre, with the arm's j1 axis on the ray from the centre at a
//     chosen bearing, so the arm reaches sideways (j1 near +90 deg).
//     For boxes the bearing is shifted until the arm plane lines up with a face.
//   * Grasp (PlanGrasp): from an ObjectEstimate (map frame) and the base pose, a pre-grasp,
//     grasp and lift pose with their IK solutions and checked Cartesian moves between them.
//     Standing objects: top-down, the gripper pitched between min_top_pitch and pi (tried
//     nearest preferred_pitch first), the grasp centre grip_depth below the top, the fingers
//     closing across two faces of a box (the pair needing the smaller wrist roll) or across
//     a cylinder (for a box the pads must be within max_face_misalignment of its faces,
//     which pitched grasps reach only when the arm plane is near a face direction, so
//     steeper pitches are tried too); the approach comes along the gripper axis from
//     approach_distance back (the wrist then needs less reach than straight above), or
//     horizontally from the robot's side at the edge of the reach; the lift goes straight
//     up, or at the edge of the reach lift_clear up and then up while pulling lift_pull
//     towards the robot. When no top-down grasp is
//     feasible, a side grasp (gripper horizontal, fingers closing horizontally) for
//     cylinders and for boxes whose faces line up with the arm. Lying objects: top-down, the
//     fingers closing across the object's axis, so that turning the gripper later brings the
//     axis upright (PlanStandUp). The palm must stay clear of the object, the fingertips above
//     the table.
//     The plan records the object in the grasp frame (for carrying checks and placing).
//   * Held check: the finger gap after closing against the expected width.
//   * Placement (PlanPlace): the gripper orientations that bring the held object's axis
//     upright (closed form: two rolls, two signs), the grasp centre chosen so the object's
//     bottom is place_clearance above the table at the spot; lowering and retreat (after
//     release) along the gripper axis. PlanStandUp: the same for an object picked lying,
//     the arm leaning back over its own axis (the wrist's roll range has no room otherwise).
//   * Spots (PlacementCandidates / ChoosePlacementSpot): rings on the target table from
//     rim_margin inside the rim inwards, spot centres `spacing` apart along each ring; the
//     free spot (at least `spacing` from every placed object) nearest a reference point (the
//     arm) is chosen.
#ifndef YOUBOT_SERVER_AUTONOMY_MANIPULATION_GRASP_PLANNER_H_
#define YOUBOT_SERVER_AUTONOMY_MANIPULATION_GRASP_PLANNER_H_

#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "server/autonomy/manipulation/arm_kinematics.h"
#include "server/autonomy/manipulation/arm_motion.h"
#include "server/autonomy/perception/object_estimator.h"

namespace youbot::autonomy::manipulation {

// A round table as estimated (map frame).
struct TableEstimate {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double radius = 0.4;
  double height = 0.185;
};

struct DockOptions {
  double standoff = 0.62;         // m, table centre to the base's long axis (radius + half width + gap)
  double bearing_search = 0.8;    // rad either side of the object's bearing
  double bearing_step = 0.005;    // rad
  double alignment_tolerance = 0.03;  // rad; an arm plane this close to a box face direction is aligned
};

// The base pose (x, y, yaw; map frame) side-on to the table, the table on the left, the j1
// axis on the ray from the centre at `bearing`.
Eigen::Vector3d DockPose(const TableEstimate& table, double bearing, const ArmGeometry& arm = {},
                         const DockOptions& options = {});

// The dock bearing for grasping `object`: its own bearing from the table centre, or for a
// box (standing or lying) the nearest bearing from which the arm plane runs along a face
// normal's perpendicular, so a pitched gripper's pads can face the box squarely.
double DockBearing(const TableEstimate& table, const perception::ObjectEstimate& object,
                   const DockOptions& options = {});

enum class GraspKind { kTopDown, kSide };
const char* ToString(GraspKind kind);

struct GraspOptions {
  double base_size = 0.05;          // m, box side and cylinder diameter: the width gripped
  double preferred_pitch = 2.44;    // rad (140 deg), measured to hold in the physics test
  double min_top_pitch = 2.0;       // rad (115 deg)
  double pitch_step = 0.0873;       // rad (5 deg)
  double grip_depth = 0.008;        // m of the object above the grasp centre
  double lying_grip = 0.005;        // m, grasp centre above a lying object's middle
  double tip_clearance = 0.008;     // m between the fingertips and the table top
  double pad_half_length = 0.0225;  // m, finger pad, grasp centre to tip along the axis
  double pad_half_width = 0.011;    // m, finger pad across
  double palm_clearance = 0.003;    // m between the palm and the object
  double approach_distance = 0.06;  // m, pre-grasp back from the grasp along the gripper axis
  double max_face_misalignment = 0.17;  // rad between the pads and a box face
  double side_approach = 0.08;      // m, pre-grasp back along the gripper axis (side)
  double lift_height = 0.10;        // m
  double lift_clear = 0.03;         // m straight up before pulling in (when straight up is out of reach)
  double lift_pull = 0.10;          // m towards the robot while rising (idem)
  double side_min_height = 0.04;    // m, lowest side grasp centre above the table (palm)
  double side_box_alignment = 0.15; // rad, largest face misalignment for a side grasp
  bool allow_side = true;
  double max_opening = 0.082;       // m between the pads fully open
  double opening_margin = 0.01;     // m on each side of the object when approaching
  double closed_gap = 0.002;        // m between the pads closed on nothing
  double held_tolerance = 0.012;    // m, |gap - width| of a held object
  double place_clearance = 0.003;   // m, object bottom above the table when released
  double limit_margin = 0.02;       // rad kept from the joint limits in grasp and place poses
  bool allow_flip = false;          // grasp with the arm leaning back over its own axis
  // m the other objects' boxes are inflated by when a grasp must pass between them
  // (RankObjects, for an object less than min_clearance from a neighbour)
  double neighbour_margin = 0.01;
};

// The IK options of grasp and place poses; `holding` drops the roll symmetry (a half turn
// of the gripper turns a held object too).
IkOptions GraspIk(const GraspOptions& options, bool holding);

struct GraspPlan {
  bool ok = false;
  std::string reason;               // why not, when !ok
  GraspKind kind = GraspKind::kTopDown;
  GripperPose pre_grasp, grasp, lift;  // base frame
  JointVector q_pre{}, q_grasp{}, q_lift{};
  JointTrajectory approach;         // pre_grasp -> grasp
  JointTrajectory lifting;          // grasp -> lift
  double width = 0.05;              // m across the fingers: the gap expected when held
  double opening_needed = 0.07;     // m
  double object_length = 0.0;       // m along the object's axis
  HeldObject held;                  // the object in the grasp frame
  Eigen::Vector3d axis_in_gripper = Eigen::Vector3d::UnitZ();  // object's axis, grasp frame
  double center_above_table = 0.0;  // m, the object's centre above the table top when grasped
};

// Plans a grasp of `object` (map frame) from the base at `base_pose` (map frame), starting
// from the arm at `current`.
GraspPlan PlanGrasp(const perception::ObjectEstimate& object, const Eigen::Vector3d& base_pose,
                    const TableEstimate& table, const ArmMotionPlanner& planner, const JointVector& current,
                    const GraspOptions& options = {});

// True when a finger gap (m between the pads) means the object is held.
bool IsHeld(double gap, const GraspPlan& plan, const GraspOptions& options = {});

struct PlacePlan {
  bool ok = false;
  std::string reason;
  GripperPose above, place, retreat;  // base frame
  JointVector q_above{}, q_place{}, q_retreat{};
  JointTrajectory lowering;           // above -> place
  JointTrajectory retreating;         // place -> retreat (after release)
};

// Plans setting the held object down standing at `spot` (map frame, on `table`).
PlacePlan PlanPlace(const GraspPlan& grasp, const Eigen::Vector2d& spot, const Eigen::Vector3d& base_pose,
                    const TableEstimate& table, const ArmMotionPlanner& planner, const JointVector& current,
                    const GraspOptions& options = {});

// Plans setting a held lying object down standing at `spot`: PlanPlace with the arm leaning
// back over its own axis allowed (j1 a half turn from the spot). A lying object is gripped
// across its axis with the fingers closing across the arm plane, and the upright placement
// turns the gripper a half turn about its axis; j5 (+-167 deg) has no room for that, the
// flipped branch (j5 = roll - pi) has. When the pose approach_distance above the spot is not
// reachable, half that.
PlacePlan PlanStandUp(const GraspPlan& grasp, const Eigen::Vector2d& spot, const Eigen::Vector3d& base_pose,
                      const TableEstimate& table, const ArmMotionPlanner& planner, const JointVector& current,
                      const GraspOptions& options = {});

// Plans setting the held object down at `spot` the way it was picked up: the grasp's pitch
// and roll (relative to the arm plane, which turns only about z, so the object's axis keeps
// its tilt: a lying object is set down lying on the same face), its centre as high above
// the table as when grasped. For objects PlanPlace cannot stand up (lying ones).
PlacePlan PlanPlaceAsGrasped(const GraspPlan& grasp, const Eigen::Vector2d& spot, const Eigen::Vector3d& base_pose,
                             const TableEstimate& table, const ArmMotionPlanner& planner,
                             const JointVector& current, const GraspOptions& options = {});

// The arm's world at `base_pose` (map frame) beside `table`: the robot's body and the table.
ArmWorld TableWorld(const TableEstimate& table, const Eigen::Vector3d& base_pose);

// The other objects on a table as boxes in the arm's world at `base_pose`: standing ones
// their footprint up to their height, lying ones `length` along their axis, each inflated
// by `margin`.
void AddObjectBoxes(std::span<const perception::ObjectEstimate> objects, const TableEstimate& table,
                    const Eigen::Vector3d& base_pose, double half_width, double margin, ArmWorld* world);

// True when the grasp's pre-grasp and approach keep the arm (the open pads included) clear
// of `world`, and its lift keeps the arm and the held object clear of `world`'s boxes (not
// of the table the object leaves).
bool GraspClearsWorld(const GraspPlan& grasp, const ArmWorld& world, const ArmMotionPlanner& planner);

// The next object to pick: every estimate on the source table with its free space (the
// smallest footprint gap to a neighbour, perception::FootprintGap) and a grasp planned from
// its dock pose. Graspable: a plan, and either at least min_clearance free all round for
// the open pads, or, nearer a neighbour than that, a plan whose pre-grasp, approach and
// lift clear every neighbour's box (AddObjectBoxes, inflated by neighbour_margin): the pads
// close along one direction, so a neighbour beside the other faces does not stop them.
// Graspable ones come first, the most free first; the others follow with the reason.
struct ObjectChoice {
  int index = -1;                 // into the estimates given
  bool graspable = false;
  std::string reason;             // when not graspable
  double clearance = 1e9;         // m to the nearest neighbour's outline
  double bearing = 0.0;           // rad, dock bearing
  Eigen::Vector3d dock = Eigen::Vector3d::Zero();  // base pose (map frame)
  GraspPlan plan;
};
std::vector<ObjectChoice> RankObjects(std::span<const perception::ObjectEstimate> objects, const TableEstimate& table,
                                      const ArmMotionPlanner& planner, const JointVector& current,
                                      double min_clearance = 0.03, const GraspOptions& options = {},
                                      const DockOptions& dock = {});

struct StowOptions {
  double min_reach = 0.18;   // m ahead of the j1 axis, searched outwards
  double max_reach = 0.40;
  double min_height = 0.28;  // m, grasp centre above the floor, searched upwards
  double max_height = 0.55;
  double step = 0.02;        // m
  // Clear of a world (a front-on stow): when no joint move from the lift pose clears it, the
  // gripper first moves in a straight line up by a rise and in towards the j1 axis by a
  // pull (each pair tried, smallest move first), then the joint move.
  std::vector<double> via_rises = {0.05, 0.10};  // m
  std::vector<double> via_pulls = {0.0, 0.10, 0.20};  // m
};

// The carrying pose for a held object: the grasp's pitch and roll kept (a standing object
// stays upright), the arm turned forward over the front of the base, the lowest and
// nearest grasp-centre position where the arm and the object clear the robot's body.
// Returns the joint move there from `current`.
MotionResult PlanStow(const GraspPlan& grasp, const ArmMotionPlanner& planner, const JointVector& current,
                      const GraspOptions& options = {}, const StowOptions& stow = {});

// The same, clear of `world` too (its robot body is replaced by RobotBody()): after a grasp
// from a front-on dock the front of the base faces the table, so the stow pose and the move
// there must clear the table and the objects on it, through a via pose up and in when the
// joint move alone does not.
MotionResult PlanStow(const GraspPlan& grasp, const ArmMotionPlanner& planner, const JointVector& current,
                      ArmWorld world, const GraspOptions& options = {}, const StowOptions& stow = {});

struct PlacementOptions {
  double rim_margin = 0.08;   // m from the rim to the outer ring of spot centres
  double spacing = 0.10;      // m between spot centres (and from placed objects)
  double ring_step = 0.10;    // m between rings
  double min_ring_radius = 0.05;  // m; the centre spot is used below it
};

// Every spot on the table, outer ring first (map frame).
std::vector<Eigen::Vector2d> PlacementCandidates(const TableEstimate& table, const PlacementOptions& options = {});
// The free spot nearest `reference`, or nothing when the table is full.
std::optional<Eigen::Vector2d> ChoosePlacementSpot(const TableEstimate& table, std::span<const Eigen::Vector2d> placed,
                                                   const Eigen::Vector2d& reference,
                                                   const PlacementOptions& options = {});

// Map <-> base frame for a base pose (x, y, yaw).
Eigen::Vector3d MapToBase(const Eigen::Vector3d& base_pose, const Eigen::Vector3d& p);
Eigen::Vector3d BaseToMap(const Eigen::Vector3d& base_pose, const Eigen::Vector3d& p);

}  // namespace youbot::autonomy::manipulation

#endif  // YOUBOT_SERVER_AUTONOMY_MANIPULATION_GRASP_PLANNER_H_
