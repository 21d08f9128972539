// Nudge: sliding a standing object that is out of the arm's reach (near a table's centre)
// outwards, into reach, by sweeping the open gripper around the j1 axis.
//
// From the side-on grasp dock the j1 axis is 0.62 m from the table centre and the grasp
// centre reaches at most ~0.5 m at table height, so objects within ~0.12 m of the centre
// cannot be picked. Docked front-on instead (the base's front `dock_gap` from the rim), the
// j1 axis is ~0.55 m from the centre and the gripper, held nearly horizontal, reaches the
// object. The nudge (PlanNudge):
//   1. The open gripper (fingers closing across the arm plane, pitch between min_pitch and
//      max_pitch) is lowered straight down over the object so the object stands between the
//      pads ("caged"), the pads' lowest point `tip_clearance` above the table (a low push
//      does not tip the object: a 5 cm object tips when pushed higher than about half its
//      width over the friction coefficient), the object's centre `offset` beyond the grasp
//      centre so the palm stays clear of it.
//   2. j1 alone sweeps by `sweep`: the trailing pad pushes the object along a circle about
//      the j1 axis. Circle points move away from the table centre as j1 turns
//      (d^2 = D^2 + R^2 - 2 D R cos(phi)); the sweep ends once the object's predicted centre
//      is `min_final_distance` from the table centre.
//   3. j1 turns back by `back_off` (the pad leaves the object), the gripper rises straight up.
// Checked: IK within limits for every pose, the arm's collision model (arm_motion.h)
// against the robot, the table and every other object (boxes) in every pose of the
// lowering and of the sweep, the palm and the links clear of the pushed object, the
// object's predicted path (`min_clearance` from every other object's footprint, on the
// table with `rim_margin`), and, when check_graspable, that PlanGrasp succeeds for the
// predicted end pose from its side-on dock. Only standing objects are nudged.
// ChooseNudge searches the dock bearing (front-on dock poses around the object's bearing)
// and returns the first plan that works, nearest the object's own bearing first.
#ifndef YOUBOT_SERVER_AUTONOMY_MANIPULATION_NUDGE_PLANNER_H_
#define YOUBOT_SERVER_AUTONOMY_MANIPULATION_NUDGE_PLANNER_H_

#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "server/autonomy/manipulation/arm_kinematics.h"
#include "server/autonomy/manipulation/arm_motion.h"
#include "server/autonomy/manipulation/arm_sequence.h"
#include "server/autonomy/manipulation/grasp_planner.h"
#include "server/autonomy/perception/object_estimator.h"

namespace youbot::autonomy::manipulation {

struct NudgeOptions {
  double dock_gap = 0.03;            // m, base front to the table rim (front-on dock)
  double base_front = 0.285;         // m, base centre to its front
  double bearing_search = 0.8;       // rad either side of the object's bearing (ChooseNudge)
  double bearing_step = 0.02;        // rad
  double min_pitch = 1.75;           // rad (100 deg) of the gripper axis from straight up
  double max_pitch = 2.1;            // rad (120 deg)
  double pitch_step = 0.087;         // rad (5 deg)
  double tip_clearance = 0.012;      // m, lowest point of the pads above the table top
  double min_offset = 0.0;           // m, object centre beyond the grasp centre (radially)
  double max_offset = 0.02;          // m
  double offset_step = 0.005;        // m
  double cage_clearance = 0.004;     // m each side between the object and the open pads when lowering
  double palm_clearance = 0.004;     // m, palm and links from the pushed object
  // m, link radius near the pushed object: the wrist motor's (sim/models/youbot.xml); the
  // motion planner's spheres (link_radius 0.035) stay in use against everything else.
  double link_radius = 0.028;
  double approach_height = 0.08;     // m, lowered from this much above the push height
  double approach_in = 0.06;         // m, or brought in radially from this much nearer the robot
  double approach_rise = 0.01;       // m above the push height
  double lift_height = 0.08;         // m, raised after the push
  double back_off = 0.03;            // rad of j1 back after the push (the pad leaves the object)
  double min_final_distance = 0.22;  // m, object centre from the table centre at the end
  double rim_margin = 0.08;          // m, object outline from the rim, all along its path
  double max_sweep = 0.8;            // rad of j1
  // rad of j1 added to the sweep: the object turns less than the pad's geometry predicts
  // (nudge_physics_test, the default house's easy table: 2.2 deg less without it).
  double sweep_extra = 0.05;
  double sweep_step = 0.01;          // rad between checks
  double sweep_speed = 0.12;         // rad/s of j1 while pushing (mean)
  double min_clearance = 0.04;       // m, pushed object's footprint from every other one's
  double object_margin = 0.01;       // m the other objects are inflated by for the arm check
  double object_half = 0.025;        // m, half the object's base (50 mm)
  double pad_inner = 0.041;          // m, arm plane to an open pad's inner face
  bool check_graspable = true;       // the predicted end pose must have a grasp plan
  // rad either side of the object's bearing searched for a grasp from a front-on dock
  // (ChooseFrontGrasp; the default house's lying pink box is grasped 1.0 rad off its own)
  double grasp_bearing_search = 1.3;
  double grasp_bearing_step = 0.05;  // rad
};

struct NudgePlan {
  bool ok = false;
  std::string reason;                     // why not, when !ok
  Eigen::Vector3d base_pose = Eigen::Vector3d::Zero();  // map frame (the pose planned from)
  double pitch = 0.0;                     // rad, gripper pitch while pushing
  double offset = 0.0;                    // m, object centre beyond the grasp centre
  double sweep = 0.0;                     // rad of j1, signed
  double push_height = 0.0;               // m, grasp centre above the floor
  perception::ObjectEstimate expected;    // the object's predicted estimate afterwards (map frame)
  double expected_distance = 0.0;         // m, its centre from the table centre
  JointVector q_above{}, q_start{}, q_end{}, q_back{}, q_lifted{};
  JointTrajectory lowering;               // above -> start (beside the object, pads around it)
  JointTrajectory sweeping;               // start -> end (j1 only)
  JointTrajectory backing;                // end -> back (j1 only)
  JointTrajectory lifting;                // back -> lifted (straight up)
  bool closed_gripper = false;            // a push (PlanPush, PlanClusterSweep): the gripper closes first
  std::vector<perception::ObjectEstimate> carried;  // a cluster sweep: every object it carries, as predicted
};

// JSON (absent fields keep their defaults; LoadOptions in server/autonomy/perception/options_json.h
// rejects unknown ones).
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(NudgeOptions, dock_gap, base_front, bearing_search, bearing_step,
                                                min_pitch, max_pitch, pitch_step, tip_clearance, min_offset,
                                                max_offset, offset_step, cage_clearance, palm_clearance, link_radius,
                                                approach_height, approach_in, approach_rise, lift_height, back_off, min_final_distance,
                                                rim_margin, max_sweep, sweep_extra, sweep_step, sweep_speed, min_clearance,
                                                object_margin, object_half, pad_inner, check_graspable,
                                                grasp_bearing_search, grasp_bearing_step)

// The base pose (x, y, yaw; map frame) facing the table centre from `bearing`, its front
// dock_gap from the rim.
Eigen::Vector3d NudgeDockPose(const TableEstimate& table, double bearing, const NudgeOptions& options = {});

// Plans a nudge of `object` (map frame) from the base at `base_pose` (map frame), the arm
// at `current`. `others` are the other objects on the table (map frame).
NudgePlan PlanNudge(const perception::ObjectEstimate& object, std::span<const perception::ObjectEstimate> others,
                    const TableEstimate& table, const Eigen::Vector3d& base_pose, const ArmMotionPlanner& planner,
                    const JointVector& current, const NudgeOptions& options = {},
                    const GraspOptions& grasp = {}, const DockOptions& dock = {});

// Searches the front-on dock bearing (nearest the object's own first) and returns the first
// feasible nudge, planned from NudgeDockPose(table, bearing); the reason of the object's own
// bearing when none is.
NudgePlan ChooseNudge(const perception::ObjectEstimate& object, std::span<const perception::ObjectEstimate> others,
                      const TableEstimate& table, const ArmMotionPlanner& planner, const JointVector& current,
                      const NudgeOptions& options = {}, const GraspOptions& grasp = {},
                      const DockOptions& dock = {});

// A grasp from a front-on (nudge) dock, for objects no side-on dock reaches (the j1 axis
// is 0.07 m nearer the table centre front-on): front-on dock bearings searched nearest the
// object's own first, the first bearing where PlanGrasp works and the approach and the
// lift keep the arm (pads included) clear of `others` (boxes of their footprint, lying ones
// along their axis, inflated by object_margin).
struct FrontGrasp {
  bool ok = false;
  std::string reason;                                    // the own bearing's, when !ok
  double bearing = 0.0;                                  // rad
  Eigen::Vector3d base_pose = Eigen::Vector3d::Zero();   // map frame
  GraspPlan plan;
};
FrontGrasp ChooseFrontGrasp(const perception::ObjectEstimate& object,
                            std::span<const perception::ObjectEstimate> others, const TableEstimate& table,
                            const ArmMotionPlanner& planner, const JointVector& current,
                            const NudgeOptions& options = {}, const GraspOptions& grasp = {});

// Push: a closed-gripper j1 sweep that slides one object of a packed cluster out of it.
// Where PlanNudge cages the object between the open pads (every neighbour 4 cm from its
// path), the push needs room on one side only:
//   1. The closed gripper (roll pi/2: the pads, 22 mm across, are the pusher; the palm
//      behind them is narrower than the object's lead) is lowered straight down (or brought
//      in from the robot's side) beside the object, `lead_clearance` from its face across
//      the arm plane, the pads' lowest point tip_clearance and the palm's palm_clearance
//      above the table, the object's
//      centre up to max_offset beyond the grasp centre.
//   2. j1 alone turns towards the object: the pads push it along the circle about the j1
//      axis (its predicted pose turns with it). The path must stay on the table (rim_margin)
//      and never come nearer a neighbour than it started (less shrink_tolerance) nor nearer than
//      min_clearance unless it already was. The sweep ends at the first angle where the
//      object is `free_clearance` from every other, min_outward farther from the table
//      centre than it started, and a grasp exists there (a side-on dock PlanGrasp or
//      ChooseFrontGrasp), plus sweep_extra.
//   3. j1 backs off, the gripper rises.
// Checked like a nudge: the arm against the robot, the table and the other objects in every
// pose of the lowering (the pushed object too) and of the sweep, the palm and the links
// clear of the pushed object where it is predicted. Standing and lying objects (lying
// cylinders only along their axis: pushed across it they roll); tilted ones are refused.
struct PushOptions {
  double lead_clearance = 0.008;   // m, pads to the object's face before the push
  double pusher_half = 0.011;      // m, half the closed pads across the arm plane
  double free_clearance = 0.035;   // m from every other object's footprint at the end
  // m a neighbour's footprint gap may shrink along the path (the predicted footprint turns
  // with j1, so an object leaving a neighbour it touches may graze it at first)
  double shrink_tolerance = 0.006;
  double max_sweep = 0.7;          // rad of j1
  // m the object must end farther from the table centre than it started (pushes go out of
  // the cluster; a lying cylinder pushed inwards rolled 4 cm past its prediction)
  double min_outward = 0.02;
  // rad, largest angle between a lying cylinder's axis and the push (across it, it rolls)
  double max_roll_angle = 0.5;
  // rad of the gripper axis from straight up (from NudgeOptions::min_pitch): at roll pi/2
  // the palm (116 mm across the fingers' stroke) stands in the arm plane, so a nearly
  // horizontal gripper must push high; steeper pitches push lower
  double max_pitch = 2.8;
  double palm_clearance = 0.012;   // m, the palm's lowest point above the table
  double graspable_step = 0.05;    // rad of sweep between grasp checks once free
  double grasp_search = 0.6;       // rad either side for the front-on grasp check at the end
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(PushOptions, lead_clearance, pusher_half, free_clearance, shrink_tolerance, max_sweep, min_outward, max_roll_angle,
                                                max_pitch, palm_clearance,
                                                graspable_step, grasp_search)

NudgePlan PlanPush(const perception::ObjectEstimate& object, std::span<const perception::ObjectEstimate> others,
                   const TableEstimate& table, const Eigen::Vector3d& base_pose, const ArmMotionPlanner& planner,
                   const JointVector& current, const PushOptions& push = {}, const NudgeOptions& options = {},
                   const GraspOptions& grasp = {}, const DockOptions& dock = {});

// Searches the front-on dock bearing (nearest the object's own first, options.bearing_search
// either side in steps of push.graspable_step) for the first feasible push.
NudgePlan ChoosePush(const perception::ObjectEstimate& object, std::span<const perception::ObjectEstimate> others,
                     const TableEstimate& table, const ArmMotionPlanner& planner, const JointVector& current,
                     const PushOptions& push = {}, const NudgeOptions& options = {}, const GraspOptions& grasp = {},
                     const DockOptions& dock = {});

// Cluster sweep: a closed-gripper j1 sweep through a packed cluster that carries every
// object in its path along, for clusters where no object can be pushed out alone (PlanPush
// needs every neighbour to stay behind the pushed object, and none does in a cluster
// packed near the table centre, most of which no grasp dock reaches).
//   1. Prediction, one-dimensional along circles about the j1 axis: the closed pads move on
//      the circle of `radius` (from j1); an object whose radial extent overlaps the pads' is
//      carried one contact width ahead of them along its own circle, and an object whose
//      radial extent overlaps a carried one's is carried one contact width ahead of that
//      (sliding off sideways is not modelled, so the chain's predicted travel bounds the real one).
//   2. Candidates: both sweep directions, pad radii from min_radius to max_radius; the pads
//      start lead_clearance before the first object they meet, in free space. The sweep ends
//      at the angle with the best score, the summed distance the objects gain towards
//      reach_distance from the table centre (farther out is not scored), counting only
//      contacts that overlap by more than sure_overlap of the extents (a glancing one slides
//      the object aside), and every object any contact may carry must stay rim_margin
//      inside the rim at every angle up to it. At least min_gain.
//   3. The arm, in the best-scored candidates first: the closed gripper (roll pi/2, as for a
//      push) lowered beside the first object, every pose of the lowering clear of the robot,
//      the table and every object, the sweep clear of the objects it does not carry, the
//      palm and links clear of the first carried object, then back off and lift.
// The plan's `expected` is the carried object predicted to gain the most; `carried` lists
// every carried object as predicted at the end. The scan afterwards is what counts.
struct ClusterSweepOptions {
  double pusher_half = 0.013;     // m, half the closed pads' footprint, along and across the arm plane
  double lead_clearance = 0.008;  // m, pads to the first object's outline before the sweep
  double start_clearance = 0.006; // m, pads to every other outline where they are lowered
  double min_radius = 0.30;       // m from the j1 axis
  double max_radius = 0.52;       // m
  double radius_step = 0.01;      // m
  double angle_step = 0.02;       // rad of j1 between predictions
  double max_sweep = 0.9;         // rad of j1
  double rim_margin = 0.05;       // m, every carried outline from the rim
  double reach_distance = 0.22;   // m from the table centre where an object counts as out of the cluster
  double min_gain = 0.04;         // m, summed over the objects
  double sure_overlap = 0.6;      // of the two half extents, for a contact the score counts
  int max_arm_checks = 60;        // candidates checked with the arm, best scored first
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(ClusterSweepOptions, pusher_half, lead_clearance, start_clearance,
                                                min_radius, max_radius, radius_step, angle_step, max_sweep,
                                                rim_margin, reach_distance, min_gain, sure_overlap, max_arm_checks)

// The best cluster sweep from the base at `base_pose` (map frame, front-on: NudgeDockPose)
// over all `objects` on the table (map frame).
NudgePlan PlanClusterSweep(std::span<const perception::ObjectEstimate> objects, const TableEstimate& table,
                           const Eigen::Vector3d& base_pose, const ArmMotionPlanner& planner,
                           const JointVector& current, const ClusterSweepOptions& sweep = {},
                           const PushOptions& push = {}, const NudgeOptions& options = {},
                           const GraspOptions& grasp = {});

// The best cluster sweep over the front-on docks at `bearings` (rad from the table centre),
// candidates of every dock ranked together.
NudgePlan ChooseClusterSweep(std::span<const perception::ObjectEstimate> objects, const TableEstimate& table,
                             std::span<const double> bearings, const ArmMotionPlanner& planner,
                             const JointVector& current, const ClusterSweepOptions& sweep = {},
                             const PushOptions& push = {}, const NudgeOptions& options = {},
                             const GraspOptions& grasp = {});

// Open (a push: close), joint move to above the object (`to_above`, e.g. planner.JointMove(now, q_above)),
// lower, sweep, back off, lift.
std::vector<ArmStep> NudgeSteps(const NudgePlan& plan, const JointTrajectory& to_above);

}  // namespace youbot::autonomy::manipulation

#endif  // YOUBOT_SERVER_AUTONOMY_MANIPULATION_NUDGE_PLANNER_H_
