// TransferObjectsBehavior: move every object of a source table onto a target table,
// standing, from RobotIO only (the tables of the last identification are the priors).
//
// One object at a time:
//   planning    a path (Theta*) to a staging pose: the dock pose pushed staging_offsets[0]
//               radially outwards (the dock itself lies inside the costmap's inflation of
//               the table); other offsets, then other bearings, when its cell is blocked;
//   approaching the holonomic path follower along it; a blocked path or stuck_timeout
//               without stuck_progress replans; a leg fails after max_plans plans without
//               stuck_progress towards its end (progress gives the budget back); plan
//               attempts are replan_wait apart, the base standing still in between;
//   docking     closed loop on the pose estimate (manipulation/table_docking.h): to the
//               staging pose, then in along the dock circle to the dock pose at the wanted
//               bearing (moving between bearings at one table follows the circle too);
//   scanning    the casing pointed at the table, one pi/4 and detail_pans.size() pi/8
//               depth scans, stitched with the pose each was taken at;
//   analysing   the table circle refitted from the scan (perception::AnalyzeTable) and the
//               dock pose recomputed from it; a base more than realign_distance/_yaw off
//               docks again and re-scans (at most max_realigns times). At the source: the
//               objects estimated, ranked (RankObjects), the next one chosen; when its dock
//               bearing is not the current one the base orbits there and scans again; the
//               grasp is planned from the pose the scan was taken at (so perception and arm
//               share one frame). At the target: the occupied spots are the ones this
//               transfer placed plus every object the scan sees; the free spot nearest the
//               arm that PlanPlace accepts is taken;
//   grasping    PickSteps through ArmSequence (open, pre-grasp, approach, close, hold check
//               against the finger gap, lift). A failed attempt opens the gripper, backs out
//               and homes the arm, and the object is tried again after a re-scan from a dock
//               bearing retry_bearing_step further round (alternating sides), at most
//               max_attempts times, then reported failed with the reason;
//   stowing     PlanStow and a hold check;
//   carrying    undock (back to the staging pose), plan and drive to the target table;
//   placing     PlaceSteps (over the spot, lower, release, retreat, arm up); an object
//               picked lying is stood up (PlanStandUp) at the first spot where the arm can,
//               after one redock with a free spot straight ahead (lying), else set down
//               lying farther in (lying.rim_margin);
//   verifying   a scan of the target: the object must stand within verify_distance of its
//               spot to count as moved;
//   homing      the empty arm back to `home`; then undock and back to the source.
// It ends kSucceeded when a scan of the source table shows no object that has not already
// failed, confirmed by a second scan from the staging pose (from the dock the narrow view
// misses the near part of the table top) (the per-object outcomes are in transfers()), kFailed when a table cannot be
// reached or seen, or the held object cannot be placed anywhere (it stays stowed).
// Objects the arm cannot reach from any side-on dock (near the table centre) are nudged
// outwards first (manipulation/nudge_planner.h): the base goes round to the front-on nudge
// dock (AroundTable waypoints: out, along a circle while turning, in), the nudge is
// re-planned from the pose reached, NudgeSteps run, the arm goes home, the base returns to
// a side-on dock and re-scans. At most limits.nudges_per_object per object; an object still out of reach
// (or with no feasible nudge) is reported "out of reach" with the reason.
// A packed object no side-on dock can grasp (one alone out of reach: after its nudge) is
// tried from a front-on dock (ChooseFrontGrasp: round to it, re-plan from the pose reached,
// pick, stow clear of the table, back straight out gently, carry). Then a push out of a packed cluster
// (ChoosePush), then, when no object can leave the cluster alone, a cluster sweep
// (ChooseClusterSweep over the front-on docks the costmap shows clear), each within its
// budget per transfer; a push that leaves its object where it was (or whose plan fails from
// the dock reached) and a sweep refused at its dock are not tried again and again
// (NudgeLimits); the scan afterwards decides again.
//
// Cancel(): the base gets zero velocity at once. The arm is made safe first: a held
// object stays held and goes to the stow pose, an empty gripper opens and the arm goes
// home. While that runs the status stays kRunning with phase "stowing (canceling)"; it
// becomes kCanceled once the arm is there (at most cancel_timeout). When the arm was
// already safe it is kCanceled at once. If the caller stops ticking after Cancel(), the
// arm servos hold their last targets and the gripper its state (a held object stays held).
#ifndef YOUBOT_SERVER_AUTONOMY_MISSIONS_TRANSFER_OBJECTS_BEHAVIOR_H_
#define YOUBOT_SERVER_AUTONOMY_MISSIONS_TRANSFER_OBJECTS_BEHAVIOR_H_

#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "server/autonomy/autonomy.h"
#include "server/autonomy/control/holonomic_path_follower.h"
#include "server/autonomy/control/safety_layer.h"
#include "server/autonomy/manipulation/arm_motion.h"
#include "server/autonomy/manipulation/arm_sequence.h"
#include "server/autonomy/manipulation/grasp_planner.h"
#include "server/autonomy/manipulation/manipulation_json.h"
#include "server/autonomy/manipulation/nudge_planner.h"
#include "server/autonomy/manipulation/table_docking.h"
#include "server/autonomy/mapping/mapper.h"
#include "server/autonomy/missions/identify_tables_behavior.h"
#include "server/autonomy/missions/nudge_history.h"
#include "server/autonomy/missions/placement_reports.h"
#include "server/autonomy/missions/table_check.h"
#include "server/autonomy/perception/depth_cloud.h"
#include "server/autonomy/perception/perception_json.h"
#include "server/autonomy/perception/table_classifier.h"
#include "server/autonomy/planning/theta_star_planner.h"

namespace youbot::autonomy::missions {

// The safety layer's margins while docking: the dock leaves dock.standoff - 0.18 - radius
// between the base side and the rim, less than the normal stop margin.
inline control::SafetyOptions DockingSafety() {
  control::SafetyOptions o;
  o.stop_margin = 0.008;
  o.pass_margin = 0.006;
  return o;
}

// Travel while holding an object (LegFollowerOptions): the object is stowed about 0.4 m
// ahead of the base centre, beyond the footprint the costmap keeps clear.
struct CarryOptions {
  bool sideways = false;           // may travel sideways (one hit a door frame so, and fell)
  double acceleration = 0.5;       // m/s^2, at most
  double yaw_rate = 0.6;           // rad/s, at most (one fell in a 0.84 rad/s turn)
  double yaw_acceleration = 1.0;   // rad/s^2, at most
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(CarryOptions, sideways, acceleration, yaw_rate, yaw_acceleration)

// How often the moves that free an object are tried (0 disables a kind).
struct NudgeLimits {
  int nudges_per_object = 2;       // caging nudges, per object position
  int pushes = 16;                 // per transfer
  int cluster_sweeps = 12;         // per transfer
  // Futile pushes per object (ones that left it within futile_distance of where they were
  // tried, or whose plan failed from the dock reached) and refused cluster sweeps per
  // front-on dock (re-planned from the dock reached, none was found): the same futile move
  // is not repeated.
  int futile_pushes = 2;
  double futile_distance = 0.015;  // m
  int refused_sweeps_per_dock = 2;
  // Grasps from a front-on dock (ChooseFrontGrasp: the j1 axis 7 cm nearer the table centre
  // than side-on) per transfer, for objects no side-on dock reaches.
  int front_grasps = 10;
  // m; a move tried or planned this near an object counts for it (and a refused sweep for
  // the front-on dock this near the one it was planned from)
  double nudged_distance = 0.06;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(NudgeLimits, nudges_per_object, pushes, cluster_sweeps, futile_pushes,
                                                futile_distance, refused_sweeps_per_dock, front_grasps, nudged_distance)

// Objects picked lying.
struct LyingOptions {
  bool stand_up = true;  // set down standing (PlanStandUp) where the arm can
  // m from the rim to the outer spots for one set down lying (it may roll when released)
  double rim_margin = 0.12;
  // Docks at another bearing per object, when no spot reached from the dock lets it be stood
  // up: upright, the arm reaches the outer ring of spots only about straight ahead
  // (0.26-0.36 m from the j1 axis), so the free spot nearest the arm is brought there when
  // it lies more than stand_up_redock_angle (rad, seen from the table centre) off the dock.
  int stand_up_redocks = 1;
  double stand_up_redock_angle = 0.15;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(LyingOptions, stand_up, rim_margin, stand_up_redocks, stand_up_redock_angle)

struct TransferObjectsOptions {
  perception::TableAnalysisOptions analysis;
  perception::StitchOptions stitch;
  planning::ThetaStarOptions theta_star;
  control::PathFollowerOptions follower;
  manipulation::DockOptions dock = {0.60};  // standoff: 2 cm between the base side and the rim
  control::SafetyOptions docking_safety = DockingSafety();  // in docking and undocking moves
  manipulation::DockControlOptions dock_control;
  // Backing straight out from a front-on dock with a held object (lying objects slipped out
  // of the pads at dock_control's speed).
  manipulation::DockControlOptions carry_control = {0.6, 1.0, 0.05, 0.015, 0.2};
  manipulation::GraspOptions grasp;
  manipulation::StowOptions stow;
  manipulation::PlacementOptions placement = {0.08, 0.14};  // spots 14 cm apart: room for the open pads
  // The table refit at every dock scan and the check that a placement spot is on the table
  // top the scan sees (table_check.h).
  TableCheckOptions table_check;
  manipulation::ArmSequenceOptions sequence;
  manipulation::NudgeOptions nudge;
  // Pushes (closed-gripper sweeps out of a packed cluster, nudge_planner.h PlanPush),
  // tried when no grasp and no nudge is found.
  manipulation::PushOptions push;
  // Cluster sweeps (nudge_planner.h PlanClusterSweep: a closed-gripper sweep that carries a
  // packed cluster along), when no grasp, nudge or push is found.
  manipulation::ClusterSweepOptions cluster_sweep;
  NudgeLimits limits;
  int sweep_bearings = 32;        // front-on docks tried for a sweep, evenly round the table
  double sweep_wall_margin = 0.10;  // m, such a dock's base footprint from anything but the table
  CarryOptions carry;
  double around_offset = 0.35;    // m beyond the outer dock radius for AroundTable moves
  std::vector<double> staging_offsets = {0.35, 0.25, 0.45, 0.55};  // tried in order
  int staging_bearings = 8;       // other bearings tried each side, 0.2 rad apart
  double casing_x = -0.2;         // m, casing axis in the base frame
  double wide_view = 0.785398;    // rad (pi/4)
  double detail_view = 0.392699;  // rad (pi/8)
  std::vector<double> detail_pans = {-0.42, -0.14, 0.14, 0.42};  // rad about the pan to the centre
  double pan_tolerance = 0.01;    // rad
  double pan_timeout = 3.0;       // s
  double depth_timeout = 1.0;     // s
  double settle_speed = 0.02;     // m/s
  double dock_timeout = 25.0;     // s for one docking move
  double dock_stall_time = 4.0;   // s without 5 mm of progress ends a docking move
  double undock_tolerance = 0.05; // m at the staging pose when leaving a table
  double realign_distance = 0.03; // m between the base and the refitted dock pose
  double realign_yaw = 0.05;      // rad
  int max_realigns = 2;
  double redock_distance = 0.04;  // m; the chosen object's dock this far away: move there
  double redock_yaw = 0.06;       // rad
  int max_redocks = 3;            // per object attempt
  int max_attempts = 3;           // grasp attempts per object
  double retry_bearing_step = 0.12;  // rad
  int alternative_bearings = 3;   // per side, retry_bearing_step apart, for an object its own dock cannot grasp
  double min_clearance = 0.03;    // m free around an object for the fingers
  double object_margin = 0.01;    // m added around objects in the arm's collision world
  double same_object_distance = 0.05;  // m; estimates this close are the same object
  double verify_distance = 0.04;  // m from the spot of the placed object
  LyingOptions lying;
  int max_scan_failures = 3;      // scans without a table top before giving up
  int max_place_spots = 24;       // spots tried per placement
  double stuck_timeout = 8.0;     // s without stuck_progress while approaching
  double stuck_progress = 0.15;   // m
  int max_plans = 6;              // plans per leg without stuck_progress towards its end before it fails
  // s between plan attempts on a leg (the base stands still meanwhile): a path blocked on
  // every tick, or no path at all, spent the whole budget in under a second before.
  double replan_wait = 1.0;
  double escape_radius = 0.35;    // m
  double cancel_timeout = 20.0;   // s for the arm to stow after Cancel()
  double max_duration = 0.0;      // s of sim time, 0 = no limit
  manipulation::JointVector home = {0.0, 0.0, 0.0, 0.0, 0.0};  // empty arm while driving
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(TransferObjectsOptions, analysis, stitch, theta_star, follower, dock,
                                                docking_safety, dock_control, carry_control, grasp, stow, placement, table_check, sequence, nudge,
                                                push, cluster_sweep, limits, sweep_bearings, carry,
                                                sweep_wall_margin,
                                                around_offset, staging_offsets,
                                                staging_bearings, casing_x, wide_view, detail_view, detail_pans,
                                                pan_tolerance, pan_timeout, depth_timeout, settle_speed,
                                                dock_timeout, dock_stall_time, undock_tolerance, realign_distance,
                                                realign_yaw, max_realigns, redock_distance, redock_yaw, max_redocks,
                                                max_attempts, retry_bearing_step, alternative_bearings, min_clearance,
                                                object_margin,
                                                same_object_distance, verify_distance, lying, max_scan_failures,
                                                max_place_spots, stuck_timeout, stuck_progress, max_plans,
                                                replan_wait, escape_radius, cancel_timeout, max_duration, home)

using TransferTickInput = IdentifyTickInput;

// The path follower's options for a leg: holding an object the base travels forward only
// (unless carry.sideways), so the object leads through a door instead of sweeping along its
// frame, and accelerates and turns within the carry limits.
control::PathFollowerOptions LegFollowerOptions(const TransferObjectsOptions& options, bool holding);

class TransferObjectsBehavior {
 public:
  // `tables` from the last identification; the request names two of them.
  TransferObjectsBehavior(const TransferObjectsOptions& options, const std::vector<TableReport>& tables,
                          const TransferRequest& request, double start_time);

  // The commands for this tick (base before the safety layer, arm, gripper, casing, depth).
  CommandFrame Tick(const TransferTickInput& input, const mapping::Mapper& mapper);

  const BehaviorStatus& status() const { return status_; }
  void Cancel();
  const planning::Path& path() const { return follower_.path(); }
  std::optional<Eigen::Vector2d> goal() const { return goal_; }
  uint64_t plan_version() const { return plan_version_; }
  const std::vector<ObjectTransferReport>& transfers() const { return reports_; }
  const TransferProgress& progress() const { return progress_; }
  // True while the base moves next to a table (docking, undocking, orbiting): the caller
  // limits those commands with options().docking_safety instead of the normal margins.
  bool docking() const {
    return phase_ == Phase::kDocking || phase_ == Phase::kUndocking || phase_ == Phase::kWaypoints;
  }
  const TransferObjectsOptions& options() const { return options_; }
  // Where this transfer set objects down (map frame).
  const std::vector<Eigen::Vector2d>& placed() const { return placed_; }

 private:
  enum class Phase { kPlanning, kApproaching, kDocking, kScanning, kArm, kUndocking, kWaypoints, kDone };
  enum class AfterWaypoints { kNudge, kSourceDock, kConfirmScan, kFrontGrasp, kCarry };
  enum class Site { kSource, kTarget };
  enum class ArmTask { kNone, kPick, kStow, kPlace, kHome, kRecover, kSetBack, kNudge, kNudgeHome, kCancelStow };
  enum class ScanPurpose { kSource, kTarget, kVerify };

  manipulation::TableEstimate& table(Site s) { return s == Site::kSource ? source_ : target_; }
  void TravelTo(Site site, double bearing);
  bool PlanLeg(const TransferTickInput& input, const mapping::Mapper& mapper);
  void StartDocking(double bearing, const TransferTickInput& input);
  void StartScan(ScanPurpose purpose, const TransferTickInput& input);
  void Analyse(const TransferTickInput& input, const mapping::Mapper& mapper);
  void AnalyseSource(const TransferTickInput& input, const perception::TableAnalysis& a,
                     const mapping::Mapper& mapper);
  void AnalyseTarget(const TransferTickInput& input, const perception::TableAnalysis& a);
  void Verify(const TransferTickInput& input, const perception::TableAnalysis& a);
  // MarkFallenOver with the last scan of the target (scan_cloud_, which `a` analysed).
  void MarkPlacedFallenOver(const perception::TableAnalysis& a);
  void StartArm(ArmTask task, std::vector<manipulation::ArmStep> steps);
  void ArmFinished(const TransferTickInput& input, bool ok, const std::string& error);
  // Opens the gripper and moves the arm home: first back along the approach when
  // `reverse_approach`, and before that down the lift when `set_back` (a held object set
  // down where it was picked).
  void StartHome(const TransferTickInput& input, bool reverse_approach, ArmTask task, bool set_back = false);
  void FailItem(const std::string& reason);
  void NextItem();
  // Starts a nudge of `object` when one is feasible, else (unless `cage_only`) a push out of
  // its cluster, else a sweep through the whole cluster (`all`: every object the scan sees on
  // the table); false when none is feasible, with the reason in last_error_.
  bool TryNudge(const TransferTickInput& input, const perception::ObjectEstimate& object,
                std::span<const perception::ObjectEstimate> others, std::span<const perception::ObjectEstimate> all,
                const mapping::Mapper& mapper, bool cage_only);
  // Starts the way to a front-on dock for the first of `choices` (into `objects`, most free
  // first) that ChooseFrontGrasp can grasp between the rest of `all` (every object the scan
  // sees); false when none can (`why` then says why not, for the report), or the budget is
  // spent.
  bool TryFrontGrasp(const TransferTickInput& input, std::span<const perception::ObjectEstimate> objects,
                     std::span<const perception::ObjectEstimate> all,
                     std::span<const manipulation::ObjectChoice> choices, std::string* why);
  // For a grasp `g` planned from the pose reached: with `between_neighbours`, its approach
  // and lift must clear `others` (else g->ok turns false with the reason); then the arm's
  // move to its pre-grasp, clear of the table and `others` (g->reason says why when none).
  manipulation::MotionResult ToPreGrasp(const TransferTickInput& input,
                                        std::span<const perception::ObjectEstimate> others, bool between_neighbours,
                                        manipulation::GraspPlan* g) const;
  // Front-on dock bearings at the source table whose base footprint the costmap shows clear
  // of everything but the table.
  std::vector<double> FrontDockBearings(const mapping::Mapper& mapper) const;
  void StartWaypoints(std::vector<Eigen::Vector3d> waypoints, AfterWaypoints after, const TransferTickInput& input);
  void WaypointsDone(const TransferTickInput& input);
  void LeaveNudgeDock(const TransferTickInput& input);
  // The arm's obstacles at a table: the robot, the table, and `objects` on it as boxes.
  manipulation::ArmWorld WorldAt(const Eigen::Vector3d& pose, const manipulation::TableEstimate& t,
                                 std::span<const perception::ObjectEstimate> objects = {}) const;
  bool TrajectoryClear(const manipulation::JointTrajectory& t, const manipulation::ArmWorld& world) const;
  double PanTowards(const Eigen::Vector3d& pose, const Eigen::Vector2d& target) const;
  void Finish(BehaviorState state, const std::string& error = {});
  void UpdateStatus();

  TransferObjectsOptions options_;
  manipulation::ArmKinematics kinematics_;
  manipulation::ArmMotionPlanner planner_;
  planning::ThetaStarPlanner path_planner_;
  control::HolonomicPathFollower follower_;
  // The `holding` follower_ was built for (LegFollowerOptions, with the costmap line check);
  // none before the first leg.
  std::optional<bool> follower_holding_;
  BehaviorStatus status_;
  std::vector<ObjectTransferReport> reports_;
  TransferProgress progress_;
  Phase phase_ = Phase::kPlanning;
  std::string sub_phase_;  // the user-facing phase name
  manipulation::TableEstimate source_, target_;
  // Where the base is headed.
  Site site_ = Site::kSource;
  double bearing_ = 0.0;        // wanted dock bearing at site_
  bool at_table_ = false;       // docked (or docking) at at_site_
  Site at_site_ = Site::kSource;
  bool first_bearing_pending_ = false;  // no prior object: dock on the robot's side
  bool start_checked_ = false;          // whether the base started at a table was looked at
  double source_bearing_ = 0.0;  // the source dock bearing of the last pick
  Eigen::Vector3d undock_target_ = Eigen::Vector3d::Zero();
  int plans_ = 0;                // plans on this leg since it last made progress
  double last_plan_time_ = -1e9;  // s, the last plan attempt on this leg
  double leg_best_ = 1e9;         // m, the least path remaining on this leg
  std::optional<Eigen::Vector2d> goal_;
  Eigen::Vector3d staging_ = Eigen::Vector3d::Zero();
  double progress_time_ = 0.0;
  double best_remaining_ = 1e9;
  // Docking.
  bool staged_ = false;
  double phase_time_ = 0.0;
  double dock_best_ = 1e9;
  double dock_best_time_ = 0.0;
  int realigns_ = 0;
  int redocks_ = 0;
  // Scanning.
  ScanPurpose purpose_ = ScanPurpose::kSource;
  int scan_index_ = 0;
  bool scan_requested_ = false;
  double base_pan_ = 0.0;
  std::vector<perception::PosedCloud> clouds_;
  perception::MapCloud scan_cloud_;  // the last stitched scan (the spot check's evidence)
  bool table_consistent_ = false;    // that scan does not contradict the refitted circle
  int scan_failures_ = 0;
  // The object being moved.
  std::optional<Eigen::Vector3d> item_position_;  // last estimate (map frame)
  int attempts_ = 0;
  double retry_offset_ = 0.0;
  manipulation::GraspPlan grasp_;
  bool holding_ = false;
  std::string last_error_;
  Eigen::Vector2d spot_ = Eigen::Vector2d::Zero();
  std::vector<Eigen::Vector2d> placed_;
  std::vector<Eigen::Vector3d> failed_;  // estimates of objects given up on
  int place_redocks_ = 0;
  int place_failures_ = 0;
  int done_items_ = 0;
  // Arm.
  std::optional<manipulation::ArmSequence> sequence_;
  ArmTask arm_task_ = ArmTask::kNone;
  // Nudging and waypoint moves.
  std::vector<Eigen::Vector3d> waypoints_;
  size_t waypoint_ = 0;
  AfterWaypoints after_ = AfterWaypoints::kSourceDock;
  manipulation::NudgePlan nudge_;
  perception::ObjectEstimate nudge_object_;
  std::vector<perception::ObjectEstimate> nudge_others_;
  NudgeHistory nudged_;                  // every nudge, push and sweep, by the object it was for
  NudgeHistory refused_sweeps_;          // sweeps none was found for at their dock, by that dock
  int pushes_ = 0;                       // pushes started in this transfer
  int sweeps_ = 0;                       // cluster sweeps started in this transfer
  int front_grasps_ = 0;                 // front-on docks gone to for a grasp in this transfer
  bool front_on_pick_ = false;           // the arm task runs from a front-on dock
  NudgeKind nudge_kind_ = NudgeKind::kCage;
  bool grasp_lying_ = false;             // the held object was picked lying
  bool stood_up_ = false;                // the placement running stands a lying object up
  std::string stand_up_refusal_;         // why the last one picked lying could not be stood up
  int stand_up_redocks_ = 0;             // docks gone to for standing the held object up
  bool confirming_ = false;  // the empty-table check from farther out is running
  bool confirmed_ = false;
  // Cancel.
  bool canceling_ = false;
  double cancel_time_ = -1.0;
  uint64_t plan_version_ = 0;
};

}  // namespace youbot::autonomy::missions

#endif  // YOUBOT_SERVER_AUTONOMY_MISSIONS_TRANSFER_OBJECTS_BEHAVIOR_H_
