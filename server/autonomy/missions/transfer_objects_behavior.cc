#include "server/autonomy/missions/transfer_objects_behavior.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <span>
#include <utility>

#include "server/autonomy/missions/behavior_common.h"
#include "server/autonomy/planning/path_checker.h"

namespace youbot::autonomy::missions {
namespace {

using manipulation::ArmStep;
using manipulation::GripperStep;
using manipulation::TrajectoryStep;
using manipulation::JointVector;
using manipulation::WrapAngle;

perception::ObjectEstimate ToEstimate(const ObservedObjectReport& o) {
  perception::ObjectEstimate e;
  e.center = o.center;
  e.height = e.length = o.size.z();
  e.shape = o.shape == ObjectShapeGuess::kCylinder ? perception::ObjectShape::kCylinder : perception::ObjectShape::kBox;
  e.yaw = o.yaw;
  e.posture = o.standing ? perception::ObjectPosture::kStanding : perception::ObjectPosture::kLying;
  return e;
}

manipulation::JointTrajectory Reversed(const manipulation::JointTrajectory& t) {
  manipulation::JointTrajectory r;
  const double total = t.duration();
  for (size_t i = t.points.size(); i-- > 0;) {
    r.times.push_back(total - t.times[i]);
    r.points.push_back(t.points[i]);
  }
  return r;
}

double JointDistance(const JointVector& a, const JointVector& b) {
  double d = 0.0;
  for (int i = 0; i < 5; ++i) d = std::max(d, std::abs(a[i] - b[i]));
  return d;
}

// The k-th retry bearing offset: +step, -step, +2 step, ...
double RetryOffset(int k, double step) {
  if (k <= 0) return 0.0;
  return step * ((k + 1) / 2) * (k % 2 == 1 ? 1.0 : -1.0);
}

const char* SiteName(bool source) { return source ? "source" : "target"; }

}  // namespace

TransferObjectsBehavior::TransferObjectsBehavior(const TransferObjectsOptions& options,
                                                 const std::vector<TableReport>& tables,
                                                 const TransferRequest& request, double start_time)
    : options_(options),
      planner_(kinematics_),
      path_planner_(options.theta_star) {
  status_.state = BehaviorState::kRunning;
  status_.started = start_time;
  sub_phase_ = "planning";
  status_.phase = sub_phase_;
  const TableReport* source = nullptr;
  const TableReport* target = nullptr;
  std::string ids;
  for (const TableReport& t : tables) {
    if (t.id == request.source_table_id) source = &t;
    if (t.id == request.target_table_id) target = &t;
    ids += (ids.empty() ? "" : ", ") + t.id;
  }
  if (tables.empty()) {
    Finish(BehaviorState::kFailed, "no identified tables; run IdentifyTables first");
    return;
  }
  if (!source || !target) {
    Finish(BehaviorState::kFailed, "unknown table id '" +
                                       (!source ? request.source_table_id : request.target_table_id) +
                                       "'; the identified tables are " + ids);
    return;
  }
  if (source == target) {
    Finish(BehaviorState::kFailed, "the source and the target table are the same (" + source->id + ")");
    return;
  }
  source_ = {source->center, source->radius > 0 ? source->radius : 0.4, source->height > 0 ? source->height : 0.185};
  target_ = {target->center, target->radius > 0 ? target->radius : 0.4, target->height > 0 ? target->height : 0.185};
  progress_.item_count = static_cast<int>(source->objects.size());
  // The first dock: the most free graspable object as identified (the scan there decides).
  std::vector<perception::ObjectEstimate> prior;
  for (const ObservedObjectReport& o : source->objects) prior.push_back(ToEstimate(o));
  const auto ranked = manipulation::RankObjects(prior, source_, planner_, options_.home, options_.min_clearance,
                                                options_.grasp, options_.dock);
  site_ = Site::kSource;
  bearing_ = ranked.empty() ? 0.0 : ranked.front().bearing;
  first_bearing_pending_ = ranked.empty();
  phase_ = Phase::kPlanning;
}

void TransferObjectsBehavior::Finish(BehaviorState state, const std::string& error) {
  follower_.Clear();
  goal_.reset();
  phase_ = Phase::kDone;
  EndStatus(state, error, status_);
  sub_phase_ = status_.phase;
  ++plan_version_;
}

void TransferObjectsBehavior::Cancel() {
  if (status_.state != BehaviorState::kRunning || canceling_) return;
  canceling_ = true;
  cancel_time_ = -1.0;
  follower_.Clear();
  goal_.reset();
  sequence_.reset();
  sub_phase_ = "stowing (canceling)";
  status_.phase = sub_phase_;
  ++plan_version_;
}

void TransferObjectsBehavior::UpdateStatus() {
  if (status_.state != BehaviorState::kRunning) return;
  status_.phase = sub_phase_;
  progress_.setback = last_error_;
  double within = 0.0;
  if (holding_) within = phase_ == Phase::kArm && site_ == Site::kTarget ? 0.8 : 0.5;
  const double n = std::max(1, progress_.item_count);
  status_.fraction = std::clamp((done_items_ + within) / n, 0.0, 0.99);
  status_.frontier_count = done_items_;
}

manipulation::ArmWorld TransferObjectsBehavior::WorldAt(const Eigen::Vector3d& pose,
                                                        const manipulation::TableEstimate& t,
                                                        std::span<const perception::ObjectEstimate> objects) const {
  manipulation::ArmWorld world;
  world.robot = manipulation::RobotBody();
  world.tables.push_back(
      {manipulation::MapToBase(pose, {t.center.x(), t.center.y(), 0}).head<2>(), t.radius, t.height});
  for (const perception::ObjectEstimate& o : objects) {
    manipulation::ObstacleBox box;
    box.name = "object";
    box.center = manipulation::MapToBase(pose, o.center);
    const double half = 0.5 * options_.grasp.base_size + options_.object_margin;
    const double top = t.height + std::max(o.height, 0.5 * options_.grasp.base_size);
    box.center.z() = 0.5 * (t.height + top);
    box.half = {half, half, 0.5 * (top - t.height)};
    box.yaw = o.yaw - pose.z();
    world.boxes.push_back(box);
  }
  return world;
}

bool TransferObjectsBehavior::TrajectoryClear(const manipulation::JointTrajectory& t,
                                              const manipulation::ArmWorld& world) const {
  for (const JointVector& q : t.points) {
    if (planner_.Collision(q, world)) return false;
  }
  return true;
}

double TransferObjectsBehavior::PanTowards(const Eigen::Vector3d& pose, const Eigen::Vector2d& target) const {
  const Eigen::Vector3d base = manipulation::MapToBase(pose, {target.x(), target.y(), 0.0});
  return std::atan2(base.y(), base.x() - options_.casing_x);
}

void TransferObjectsBehavior::TravelTo(Site site, double bearing) {
  realigns_ = 0;
  if (at_table_ && site == site_) {
    bearing_ = bearing;
    staged_ = true;
    phase_ = Phase::kDocking;
    phase_time_ = -1.0;
    dock_best_ = 1e9;
    sub_phase_ = "docking";
    return;
  }
  const bool leave = at_table_;
  site_ = site;
  bearing_ = bearing;
  plans_ = 0;
  last_plan_time_ = -1e9;
  leg_best_ = 1e9;
  if (leave) {
    phase_ = Phase::kUndocking;
    phase_time_ = -1.0;
    sub_phase_ = holding_ ? "carrying" : "undocking";
  } else {
    phase_ = Phase::kPlanning;
    sub_phase_ = holding_ ? "carrying" : "planning";
  }
}

control::PathFollowerOptions LegFollowerOptions(const TransferObjectsOptions& options, bool holding) {
  control::PathFollowerOptions follower = options.follower;
  if (!holding) return follower;
  follower.sideways = follower.sideways && options.carry.sideways;
  control::VelocityLimits& limits = follower.limits;
  limits.max_acceleration = std::min(limits.max_acceleration, options.carry.acceleration);
  limits.max_yaw_rate = std::min(limits.max_yaw_rate, options.carry.yaw_rate);
  limits.max_yaw_acceleration = std::min(limits.max_yaw_acceleration, options.carry.yaw_acceleration);
  return follower;
}

bool TransferObjectsBehavior::PlanLeg(const TransferTickInput& input, const mapping::Mapper& mapper) {
  const manipulation::TableEstimate& t = table(site_);
  const auto& costmap = mapper.costmap();
  const auto& g = costmap.geometry();
  const manipulation::ArmGeometry& arm = kinematics_.geometry();
  const int n = std::max(0, options_.staging_bearings);
  for (int k = 0; k <= 2 * n; ++k) {
    const int step = (k + 1) / 2 * (k % 2 == 1 ? 1 : -1);
    const double bearing = WrapAngle(bearing_ + step * 0.2);
    for (double offset : options_.staging_offsets) {
      const Eigen::Vector3d pose = manipulation::StagingPose(t, bearing, offset, arm, options_.dock);
      const auto cell = g.CellAt(pose.head<2>());
      if (!g.Contains(cell)) continue;
      const int index = g.Index(cell);
      if (!costmap.IsTraversable(index) || costmap.cost(index) >= costmap.circumscribed_cost()) continue;
      auto path = path_planner_.Plan(costmap, input.pose.head<2>(), pose.head<2>());
      if (!path) continue;
      if (follower_holding_ != std::optional<bool>(holding_)) {  // the first leg, or holding changed
        follower_holding_ = holding_;
        follower_ = control::HolonomicPathFollower(LegFollowerOptions(options_, holding_));
        follower_.set_line_check(CostmapLineCheck(mapper.costmap(), options_.escape_radius));
      }
      follower_.SetPath(std::move(*path));
      staging_ = pose;
      goal_ = pose.head<2>();
      best_remaining_ = 1e9;
      progress_time_ = input.time;
      ++plan_version_;
      return true;
    }
  }
  return false;
}

void TransferObjectsBehavior::StartDocking(double bearing, const TransferTickInput& input) {
  bearing_ = bearing;
  phase_ = Phase::kDocking;
  phase_time_ = input.time;
  dock_best_ = 1e9;
  dock_best_time_ = input.time;
  at_table_ = true;
  sub_phase_ = "docking";
}

void TransferObjectsBehavior::StartScan(ScanPurpose purpose, const TransferTickInput& input) {
  purpose_ = purpose;
  phase_ = Phase::kScanning;
  scan_index_ = 0;
  scan_requested_ = false;
  phase_time_ = input.time;
  clouds_.clear();
  base_pan_ = PanTowards(input.pose, table(site_).center);
  sub_phase_ = purpose == ScanPurpose::kVerify ? "verifying" : "scanning";
}

void TransferObjectsBehavior::StartArm(ArmTask task, std::vector<ArmStep> steps) {
  arm_task_ = task;
  sequence_.emplace(std::move(steps), options_.sequence);
  phase_ = Phase::kArm;
  switch (task) {
    case ArmTask::kPick: sub_phase_ = "grasping"; break;
    case ArmTask::kStow: sub_phase_ = "stowing"; break;
    case ArmTask::kPlace: sub_phase_ = "placing"; break;
    case ArmTask::kHome: sub_phase_ = "stowing"; break;
    case ArmTask::kRecover: sub_phase_ = "recovering"; break;
    case ArmTask::kSetBack: sub_phase_ = "setting back"; break;
    case ArmTask::kNudge:
      sub_phase_ = nudge_kind_ == NudgeKind::kCage ? "nudging"
                   : nudge_kind_ == NudgeKind::kPush ? "pushing"
                                                     : "sweeping";
      break;
    case ArmTask::kNudgeHome: sub_phase_ = "stowing"; break;
    case ArmTask::kCancelStow: sub_phase_ = "stowing (canceling)"; break;
    case ArmTask::kNone: break;
  }
}

void TransferObjectsBehavior::StartHome(const TransferTickInput& input, bool reverse_approach, ArmTask task,
                                        bool set_back) {
  std::vector<ArmStep> steps;
  if (set_back && !grasp_.lifting.empty()) steps.push_back(TrajectoryStep("set back", Reversed(grasp_.lifting)));
  steps.push_back(GripperStep("open", false));
  JointVector from = input.sensors->arm.joints;
  if (reverse_approach && !grasp_.approach.empty()) {
    steps.push_back(TrajectoryStep("back out", Reversed(grasp_.approach)));
    from = grasp_.q_pre;
  }
  const auto move = planner_.JointMove(from, options_.home, WorldAt(input.pose, table(site_)));
  if (move.ok) steps.push_back(TrajectoryStep("home", move.trajectory));
  StartArm(task, std::move(steps));
}

void TransferObjectsBehavior::FailItem(const std::string& reason) {
  ObjectTransferReport r;
  r.index = static_cast<int>(reports_.size()) + 1;
  r.moved = false;
  r.reason = reason;
  r.attempts = attempts_;
  reports_.push_back(r);
  if (item_position_) failed_.push_back(*item_position_);
  NextItem();
}

void TransferObjectsBehavior::NextItem() {
  ++done_items_;
  item_position_.reset();
  last_error_.clear();
  attempts_ = 0;
  retry_offset_ = 0.0;
  redocks_ = 0;
  stand_up_redocks_ = 0;
  progress_.attempts = 0;
  progress_.item_count = std::max(progress_.item_count, done_items_);
  progress_.item = std::min(done_items_ + 1, std::max(progress_.item_count, 1));
}

manipulation::MotionResult TransferObjectsBehavior::ToPreGrasp(const TransferTickInput& input,
                                                              std::span<const perception::ObjectEstimate> others,
                                                              bool between_neighbours,
                                                              manipulation::GraspPlan* g) const {
  manipulation::MotionResult to_pre;
  if (!g->ok) return to_pre;
  if (between_neighbours) {
    manipulation::ArmWorld world = WorldAt(input.pose, source_);
    manipulation::AddObjectBoxes(others, source_, input.pose, options_.grasp.base_size / 2,
                                 options_.grasp.neighbour_margin, &world);
    if (!manipulation::GraspClearsWorld(*g, world, planner_)) {
      g->ok = false;
      g->reason = "the arm would hit another object";
      return to_pre;
    }
  }
  to_pre = planner_.JointMove(input.sensors->arm.joints, g->q_pre, WorldAt(input.pose, source_, others));
  if (!to_pre.ok) g->reason = "no arm move to the pre-grasp: " + to_pre.error;
  return to_pre;
}

bool TransferObjectsBehavior::TryFrontGrasp(const TransferTickInput& input,
                                            std::span<const perception::ObjectEstimate> objects,
                                            std::span<const perception::ObjectEstimate> all,
                                            std::span<const manipulation::ObjectChoice> choices, std::string* why) {
  if (front_grasps_ >= options_.limits.front_grasps || attempts_ >= options_.max_attempts) return false;
  for (const manipulation::ObjectChoice& c : choices) {
    // Every other object the scan sees, the ones given up on too: they are still there.
    std::vector<perception::ObjectEstimate> others;
    for (const perception::ObjectEstimate& o : all) {
      if ((o.center - objects[c.index].center).norm() > 1e-6) others.push_back(o);
    }
    const manipulation::FrontGrasp f = manipulation::ChooseFrontGrasp(
        objects[c.index], others, source_, planner_, input.sensors->arm.joints, options_.nudge, options_.grasp);
    if (!f.ok) {
      if (why->empty()) *why = "no front-on grasp: " + f.reason;
      continue;
    }
    ++front_grasps_;
    nudge_ = {};
    nudge_object_ = objects[c.index];
    nudge_others_ = std::move(others);
    item_position_ = nudge_object_.center;
    const double radius = options_.dock.standoff + options_.around_offset;
    StartWaypoints(manipulation::AroundTable(source_, input.pose, f.base_pose, radius), AfterWaypoints::kFrontGrasp,
                   input);
    return true;
  }
  return false;
}

std::vector<double> TransferObjectsBehavior::FrontDockBearings(const mapping::Mapper& mapper) const {
  const auto& costmap = mapper.costmap();
  const double half_length = options_.nudge.base_front, half_width = 0.18;
  std::vector<double> out;
  const int n = std::max(1, options_.sweep_bearings);
  for (int i = 0; i < n; ++i) {
    const double bearing = WrapAngle(-std::numbers::pi + 2 * std::numbers::pi * i / n);
    const Eigen::Vector3d base = manipulation::NudgeDockPose(source_, bearing, options_.nudge);
    bool clear = true;
    for (double x = -half_length; x <= half_length + 1e-9 && clear; x += 0.095) {
      for (double y = -half_width; y <= half_width + 1e-9 && clear; y += 0.09) {
        const Eigen::Vector2d p = manipulation::BaseToMap(base, {x, y, 0.0}).head<2>();
        const double to_rim = (p - source_.center).norm() - source_.radius;
        // Nearer something than the margin, and that something is not the table.
        clear = costmap.DistanceAt(p) >= std::min(options_.sweep_wall_margin, to_rim - 0.05);
      }
    }
    if (clear) out.push_back(bearing);
  }
  return out;
}

bool TransferObjectsBehavior::TryNudge(const TransferTickInput& input, const perception::ObjectEstimate& object,
                                       std::span<const perception::ObjectEstimate> others,
                                       std::span<const perception::ObjectEstimate> all, const mapping::Mapper& mapper,
                                       bool cage_only) {
  const Eigen::Vector2d at = object.center.head<2>();
  const int done = nudged_.CountNear(at, options_.limits.nudged_distance);
  manipulation::NudgePlan plan;
  if (options_.limits.nudges_per_object > 0 && object.posture == perception::ObjectPosture::kStanding &&
      done < options_.limits.nudges_per_object) {
    plan = manipulation::ChooseNudge(object, others, source_, planner_, input.sensors->arm.joints, options_.nudge,
                                     options_.grasp, options_.dock);
    if (!plan.ok) last_error_ = "no nudge: " + plan.reason;
  } else if (done >= options_.limits.nudges_per_object && options_.limits.nudges_per_object > 0) {
    last_error_ = "still out of reach after a nudge";
  }
  if (!plan.ok && cage_only) return false;
  const bool pushed_out =
      nudged_.CountFutile(at, options_.limits.futile_distance, NudgeKind::kPush) >= options_.limits.futile_pushes;
  if (!plan.ok && pushes_ < options_.limits.pushes && pushed_out) {
    last_error_ += (last_error_.empty() ? "" : "; ") + std::string("pushed ") +
                   std::to_string(options_.limits.futile_pushes) + " times without moving it";
  } else if (!plan.ok && pushes_ < options_.limits.pushes) {
    // Packed in (or lying): a closed-gripper push out of the cluster.
    plan = manipulation::ChoosePush(object, others, source_, planner_, input.sensors->arm.joints, options_.push,
                                    options_.nudge, options_.grasp, options_.dock);
    if (!plan.ok) {
      last_error_ += (last_error_.empty() ? "" : "; ") + std::string("no push: ") + plan.reason;
    } else {
      ++pushes_;
    }
  }
  nudge_kind_ = plan.closed_gripper ? NudgeKind::kPush : NudgeKind::kCage;
  if (!plan.ok && sweeps_ < options_.limits.cluster_sweeps) {
    // Packed so that no object can leave alone: carry the cluster along, from a dock that
    // has not refused its sweep too often.
    std::vector<double> bearings = FrontDockBearings(mapper);
    std::erase_if(bearings, [&](double b) {
      const Eigen::Vector2d dock = manipulation::NudgeDockPose(source_, b, options_.nudge).head<2>();
      const int refused = refused_sweeps_.CountNear(dock, options_.limits.nudged_distance);
      return refused >= options_.limits.refused_sweeps_per_dock;
    });
    plan = manipulation::ChooseClusterSweep(all, source_, bearings, planner_, input.sensors->arm.joints,
                                            options_.cluster_sweep, options_.push, options_.nudge, options_.grasp);
    if (!plan.ok) {
      last_error_ += (last_error_.empty() ? "" : "; ") + std::string("no cluster sweep: ") + plan.reason;
    } else {
      ++sweeps_;
      nudge_kind_ = NudgeKind::kClusterSweep;
    }
  }
  if (!plan.ok) return false;
  nudge_ = plan;
  nudge_object_ = object;
  if (nudge_kind_ == NudgeKind::kClusterSweep) {
    nudge_others_.assign(all.begin(), all.end());
  } else {
    nudge_others_.assign(others.begin(), others.end());
  }
  const double radius = options_.dock.standoff + options_.around_offset;
  StartWaypoints(manipulation::AroundTable(source_, input.pose, plan.base_pose, radius), AfterWaypoints::kNudge,
                 input);
  return true;
}

void TransferObjectsBehavior::StartWaypoints(std::vector<Eigen::Vector3d> waypoints, AfterWaypoints after,
                                             const TransferTickInput& input) {
  waypoints_ = std::move(waypoints);
  waypoint_ = 0;
  after_ = after;
  phase_ = Phase::kWaypoints;
  phase_time_ = input.time;
  dock_best_ = 1e9;
  dock_best_time_ = input.time;
  sub_phase_ = "docking";
}

void TransferObjectsBehavior::WaypointsDone(const TransferTickInput& input) {
  const JointVector& joints = input.sensors->arm.joints;
  if (after_ == AfterWaypoints::kConfirmScan) {
    confirming_ = true;
    StartScan(ScanPurpose::kSource, input);
    return;
  }
  if (after_ == AfterWaypoints::kCarry) {
    // Backed out from a front-on pick: plan the way to the target from here.
    at_table_ = false;
    const auto spot = manipulation::ChoosePlacementSpot(target_, placed_, input.pose.head<2>(), options_.placement);
    const Eigen::Vector2d d = (spot ? *spot : input.pose.head<2>()) - target_.center;
    TravelTo(Site::kTarget, std::atan2(d.y(), d.x()));
    return;
  }
  if (after_ == AfterWaypoints::kFrontGrasp) {
    // At the front-on dock: the grasp re-planned from the pose reached, between the others.
    manipulation::GraspPlan g =
        manipulation::PlanGrasp(nudge_object_, input.pose, source_, planner_, joints, options_.grasp);
    const manipulation::MotionResult to_pre = ToPreGrasp(input, nudge_others_, true, &g);
    ++attempts_;
    progress_.attempts = attempts_;
    if (!g.ok || !to_pre.ok) {
      last_error_ = "no grasp from the front-on dock reached: " + g.reason;
      nudge_ = {};
      LeaveNudgeDock(input);
      return;
    }
    grasp_ = g;
    grasp_lying_ = nudge_object_.posture == perception::ObjectPosture::kLying;
    const Eigen::Vector2d d = nudge_object_.center.head<2>() - source_.center;
    source_bearing_ = std::atan2(d.y(), d.x());
    front_on_pick_ = true;
    StartArm(ArmTask::kPick, manipulation::PickSteps(g, to_pre.trajectory));
    return;
  }
  if (after_ == AfterWaypoints::kSourceDock) {
    StartDocking(bearing_, input);
    staged_ = true;
    return;
  }
  // At the nudge dock: re-plan from the pose reached.
  manipulation::NudgePlan plan;
  switch (nudge_kind_) {
    case NudgeKind::kCage:
      plan = manipulation::PlanNudge(nudge_object_, nudge_others_, source_, input.pose, planner_, joints,
                                     options_.nudge, options_.grasp, options_.dock);
      break;
    case NudgeKind::kPush:
      plan = manipulation::PlanPush(nudge_object_, nudge_others_, source_, input.pose, planner_, joints, options_.push,
                                    options_.nudge, options_.grasp, options_.dock);
      break;
    case NudgeKind::kClusterSweep:
      plan = manipulation::PlanClusterSweep(nudge_others_, source_, input.pose, planner_, joints,
                                            options_.cluster_sweep, options_.push, options_.nudge, options_.grasp);
      break;
  }
  manipulation::MotionResult to_above;
  if (plan.ok) {
    to_above = planner_.JointMove(joints, plan.q_above, WorldAt(input.pose, source_, nudge_others_));
    if (!to_above.ok) plan.reason = "no arm move above the object: " + to_above.error;
  }
  nudged_.Record(nudge_kind_, nudge_object_.center.head<2>(),
                 plan.ok ? std::optional<Eigen::Vector2d>(plan.expected.center.head<2>()) : std::nullopt);
  if (!plan.ok || !to_above.ok) {
    if (nudge_kind_ == NudgeKind::kClusterSweep) {
      refused_sweeps_.Record(nudge_kind_, nudge_.base_pose.head<2>(), std::nullopt);
    }
    last_error_ = "no nudge from the dock reached: " + plan.reason;
    LeaveNudgeDock(input);
    return;
  }
  nudge_ = plan;
  StartArm(ArmTask::kNudge, manipulation::NudgeSteps(plan, to_above.trajectory));
}

void TransferObjectsBehavior::LeaveNudgeDock(const TransferTickInput& input) {
  // Back to a side-on dock at the (predicted) object's bearing, then a re-scan decides.
  const Eigen::Vector2d d = nudge_.expected.center.head<2>() - source_.center;
  const double bearing = nudge_.ok ? std::atan2(d.y(), d.x()) : manipulation::DockBearingOf(source_, input.pose);
  bearing_ = bearing;
  item_position_.reset();
  const Eigen::Vector3d dock = manipulation::DockPose(source_, bearing, kinematics_.geometry(), options_.dock);
  const double radius = options_.dock.standoff + options_.around_offset;
  auto w = manipulation::AroundTable(source_, input.pose, dock, radius);
  w.pop_back();  // the docking move does the last leg along the dock circle
  StartWaypoints(std::move(w), AfterWaypoints::kSourceDock, input);
}

void TransferObjectsBehavior::Analyse(const TransferTickInput& input, const mapping::Mapper& mapper) {
  scan_cloud_ = perception::StitchClouds(clouds_, options_.stitch);
  manipulation::TableEstimate& t = table(site_);
  // The table as the scan shows it, also when the estimate is farther off than the table-top
  // fit's own search reaches (the SLAM map moved since the identification).
  const TableRefit refit = RefitTable(scan_cloud_, t.center, options_.analysis, options_.table_check);
  const perception::TableAnalysis& a = refit.analysis;
  table_consistent_ = a.ok && refit.contradictions <= options_.table_check.max_contradictions;
  if (!a.ok) {
    if (++scan_failures_ >= options_.max_scan_failures) {
      Finish(BehaviorState::kFailed, std::string("the ") + SiteName(site_ == Site::kSource) +
                                         " table was not found in the depth scans from its dock (" + a.failure +
                                         ")");
      return;
    }
    StartScan(purpose_, input);
    return;
  }
  scan_failures_ = 0;
  t.center = a.table.circle.center;
  if (std::abs(a.table.circle.radius - 0.4) < 0.05) t.radius = a.table.circle.radius;
  t.height = a.table.top_height;
  // Closed-loop correction: the dock pose from the table as seen now.
  const Eigen::Vector3d dock = manipulation::DockPose(t, bearing_, kinematics_.geometry(), options_.dock);
  const manipulation::DockErrorValue e = manipulation::DockError(input.pose, dock);
  const bool confirming = confirming_;
  confirming_ = false;
  if (purpose_ != ScanPurpose::kVerify && !confirming && realigns_ < options_.max_realigns &&
      (e.distance > options_.realign_distance || std::abs(e.yaw) > options_.realign_yaw)) {
    ++realigns_;
    StartDocking(bearing_, input);
    staged_ = true;
    return;
  }
  switch (purpose_) {
    case ScanPurpose::kSource: AnalyseSource(input, a, mapper); break;
    case ScanPurpose::kTarget: AnalyseTarget(input, a); break;
    case ScanPurpose::kVerify: Verify(input, a); break;
  }
}

void TransferObjectsBehavior::AnalyseSource(const TransferTickInput& input, const perception::TableAnalysis& a,
                                            const mapping::Mapper& mapper) {
  const JointVector& joints = input.sensors->arm.joints;
  for (int guard = 0; guard < 64; ++guard) {
    std::vector<perception::ObjectEstimate> objects;
    for (const perception::ObjectEstimate& o : a.objects) {
      const bool failed = std::any_of(failed_.begin(), failed_.end(), [&](const Eigen::Vector3d& f) {
        return (f.head<2>() - o.center.head<2>()).norm() < options_.same_object_distance;
      });
      if (!failed) objects.push_back(o);
    }
    progress_.item_count = done_items_ + static_cast<int>(objects.size());
    progress_.item = std::min(done_items_ + 1, std::max(1, progress_.item_count));
    if (objects.empty()) {
      if (!confirmed_) {
        // Look again from farther out before calling the table empty.
        confirmed_ = true;
        const double b = manipulation::DockBearingOf(source_, input.pose, kinematics_.geometry());
        StartWaypoints({manipulation::StagingPose(source_, b, options_.staging_offsets.front(), kinematics_.geometry(),
                                                  options_.dock)},
                       AfterWaypoints::kConfirmScan, input);
        return;
      }
      Finish(BehaviorState::kSucceeded);
      return;
    }
    confirmed_ = false;
    const auto choices = manipulation::RankObjects(objects, source_, planner_, joints, options_.min_clearance,
                                                   options_.grasp, options_.dock);
    const manipulation::ObjectChoice* choice = &choices.front();
    if (item_position_) {
      double best = 0.08;
      choice = nullptr;
      for (const auto& c : choices) {
        const double d = (objects[c.index].center.head<2>() - item_position_->head<2>()).norm();
        if (d < best) {
          best = d;
          choice = &c;
        }
      }
      if (!choice) {
        // The object being retried is gone from where it was (knocked over or off).
        FailItem("lost after a failed grasp: " + last_error_);
        continue;
      }
    }
    const bool retrying = item_position_.has_value();
    const perception::ObjectEstimate& object = objects[choice->index];
    item_position_ = object.center;
    double choice_bearing = choice->bearing;
    if (!choice->graspable && choice->clearance >= options_.min_clearance) {
      // Not from its own dock: other bearings either side before giving up.
      for (int k = 1; k <= 2 * options_.alternative_bearings; ++k) {
        const double b = WrapAngle(choice->bearing + RetryOffset(k, options_.retry_bearing_step));
        const Eigen::Vector3d dock = manipulation::DockPose(source_, b, kinematics_.geometry(), options_.dock);
        if (manipulation::PlanGrasp(object, dock, source_, planner_, joints, options_.grasp).ok) {
          choice_bearing = b;
          break;
        }
      }
      if (choice_bearing == choice->bearing) {
        std::vector<perception::ObjectEstimate> others;
        for (size_t i = 0; i < objects.size(); ++i) {
          if (static_cast<int>(i) != choice->index) others.push_back(objects[i]);
        }
        // Standing alone out of reach: the nudge first (it leaves the object where a side-on
        // grasp works), then a grasp from a front-on dock, then a push or a sweep.
        last_error_.clear();
        std::string front;
        if (TryNudge(input, object, others, a.objects, mapper, true)) return;
        if (!retrying && TryFrontGrasp(input, objects, a.objects, choices, &front)) return;
        if (TryNudge(input, object, others, a.objects, mapper, false)) return;
        const bool reach = choice->reason.find("reach") != std::string::npos;
        FailItem((reach ? "out of reach: " : "not graspable: ") + choice->reason +
                 (last_error_.empty() ? "" : "; " + last_error_) + (front.empty() ? "" : "; " + front));
        continue;
      }
    } else if (!choice->graspable) {
      // Packed in: push it (or a nudge) out of the cluster before giving up.
      std::vector<perception::ObjectEstimate> others;
      for (size_t i = 0; i < objects.size(); ++i) {
        if (static_cast<int>(i) != choice->index) others.push_back(objects[i]);
      }
      std::string front;
      if (!retrying && TryFrontGrasp(input, objects, a.objects, choices, &front)) return;
      last_error_.clear();
      if (TryNudge(input, object, others, a.objects, mapper, false)) return;
      FailItem("not graspable: " + choice->reason + (last_error_.empty() ? "" : "; " + last_error_) +
               (front.empty() ? "" : "; " + front));
      continue;
    }
    const double wanted = WrapAngle(choice_bearing + retry_offset_);
    const Eigen::Vector3d dock = manipulation::DockPose(source_, wanted, kinematics_.geometry(), options_.dock);
    const manipulation::DockErrorValue e = manipulation::DockError(input.pose, dock);
    if ((e.distance > options_.redock_distance || std::abs(e.yaw) > options_.redock_yaw) &&
        redocks_ < options_.max_redocks) {
      ++redocks_;
      StartDocking(wanted, input);
      staged_ = true;
      return;
    }
    manipulation::GraspPlan g = manipulation::PlanGrasp(object, input.pose, source_, planner_, joints, options_.grasp);
    std::vector<perception::ObjectEstimate> others;
    for (size_t i = 0; i < objects.size(); ++i) {
      if (static_cast<int>(i) != choice->index) others.push_back(objects[i]);
    }
    // Packed in: the grasp from the pose reached must pass between the neighbours too.
    const manipulation::MotionResult to_pre =
        ToPreGrasp(input, others, choice->clearance < options_.min_clearance, &g);
    ++attempts_;
    progress_.attempts = attempts_;
    if (!g.ok || !to_pre.ok) {
      last_error_ = g.ok ? g.reason : "no grasp from the dock reached: " + g.reason;
      // Its reach was marginal from the ideal dock and is lost from the one reached: other
      // bearings do not bring it nearer, a nudge does.
      if (!g.ok && g.reason.find("out of reach") != std::string::npos &&
          choice->clearance >= options_.min_clearance && TryNudge(input, object, others, a.objects, mapper, true)) {
        return;
      }
      if (attempts_ >= options_.max_attempts) {
        FailItem(last_error_);
        continue;
      }
      retry_offset_ = RetryOffset(attempts_, options_.retry_bearing_step);
      redocks_ = 0;
      StartDocking(WrapAngle(choice_bearing + retry_offset_), input);
      staged_ = true;
      return;
    }
    grasp_ = g;
    grasp_lying_ = object.posture == perception::ObjectPosture::kLying;
    source_bearing_ = bearing_;
    StartArm(ArmTask::kPick, manipulation::PickSteps(g, to_pre.trajectory));
    return;
  }
}

void TransferObjectsBehavior::AnalyseTarget(const TransferTickInput& input, const perception::TableAnalysis& a) {
  MarkPlacedFallenOver(a);
  const JointVector& joints = input.sensors->arm.joints;
  std::vector<Eigen::Vector2d> occupied = placed_;
  for (const perception::ObjectEstimate& o : a.objects) occupied.push_back(o.center.head<2>());
  const Eigen::Vector2d j1 = manipulation::BaseToMap(input.pose, {kinematics_.geometry().j1[0], 0, 0}).head<2>();
  // The objects already there, as seen and as placed (in case the scan missed one).
  std::vector<perception::ObjectEstimate> there = a.objects;
  for (const Eigen::Vector2d& p : placed_) {
    const bool seen = std::any_of(a.objects.begin(), a.objects.end(), [&](const perception::ObjectEstimate& o) {
      return (o.center.head<2>() - p).norm() < options_.same_object_distance;
    });
    if (seen) continue;
    perception::ObjectEstimate e;
    e.center = {p.x(), p.y(), target_.height + 0.06};
    e.height = 0.12;
    there.push_back(e);
  }
  const manipulation::ArmWorld objects_world = WorldAt(input.pose, target_, there);
  std::string unverified;  // why the last spot the scan did not confirm was refused
  // The free spots nearest the arm, each planned with `plan`, until one works (`why` says why
  // the nearest one did not).
  std::string why;
  const auto refuse = [&](const std::string& reason) {
    if (why.empty()) why = reason;
  };
  const auto place_at_a_spot = [&](const manipulation::PlacementOptions& placement, auto plan) {
    std::vector<Eigen::Vector2d> avoid = occupied;
    for (int i = 0; i < options_.max_place_spots; ++i) {
      const auto spot = manipulation::ChoosePlacementSpot(target_, avoid, j1, placement);
      if (!spot) break;
      avoid.push_back(*spot);
      // Never open the gripper above anything but the table top this scan sees.
      const SpotCheck check = CheckSpot(scan_cloud_, *spot, target_.height, table_consistent_, options_.table_check);
      if (!check.ok) {
        unverified = check.reason;
        continue;
      }
      const manipulation::PlacePlan p = plan(*spot);
      if (!p.ok) {
        char where[64];
        std::snprintf(where, sizeof(where), " at %.2f m from the arm's axis", (*spot - j1).norm());
        refuse(p.reason + where);
        continue;
      }
      if (!TrajectoryClear(p.lowering, objects_world) || !TrajectoryClear(p.retreating, objects_world)) {
        refuse("lowering or retreat near an object there");
        continue;
      }
      const auto to_above = planner_.JointMove(joints, p.q_above, objects_world, grasp_.held);
      const JointVector up = {p.q_retreat[0], 0.0, 0.0, 0.0, 0.0};
      const auto away = planner_.JointMove(p.q_retreat, up, objects_world);
      if (!to_above.ok || !away.ok) {
        refuse(to_above.ok ? "arm up after the release: " + away.error : "move over the spot: " + to_above.error);
        continue;
      }
      spot_ = *spot;
      StartArm(ArmTask::kPlace, manipulation::PlaceSteps(p, to_above.trajectory, away.trajectory));
      return true;
    }
    return false;
  };
  // A lying object is stood up where the arm reaches (PlanStandUp); else it is set down as
  // it was picked, farther in (it may roll a few centimetres when released).
  const bool stand_up = grasp_lying_ && options_.lying.stand_up;
  stood_up_ = stand_up &&
              place_at_a_spot(options_.placement, [&](const Eigen::Vector2d& spot) {
                return manipulation::PlanStandUp(grasp_, spot, input.pose, target_, planner_, joints, options_.grasp);
              });
  if (stood_up_) return;
  stand_up_refusal_ = grasp_lying_ ? why : std::string();
  // Upright, the arm reaches the outer ring only about straight ahead: dock with the free
  // spot nearest the arm there and try again, once.
  if (stand_up && stand_up_redocks_ < options_.lying.stand_up_redocks) {
    if (const auto spot = manipulation::ChoosePlacementSpot(target_, occupied, j1, options_.placement)) {
      const Eigen::Vector2d d = *spot - target_.center;
      const double bearing = std::atan2(d.y(), d.x());
      const double here = manipulation::DockBearingOf(target_, input.pose, kinematics_.geometry());
      if (std::abs(WrapAngle(bearing - here)) > options_.lying.stand_up_redock_angle) {
        ++stand_up_redocks_;
        StartDocking(bearing, input);
        staged_ = true;
        return;
      }
    }
  }
  manipulation::PlacementOptions placement = options_.placement;
  if (grasp_lying_) placement.rim_margin = std::max(placement.rim_margin, options_.lying.rim_margin);
  if (place_at_a_spot(placement, [&](const Eigen::Vector2d& spot) {
        return grasp_lying_ ? manipulation::PlanPlaceAsGrasped(grasp_, spot, input.pose, target_, planner_, joints,
                                                               options_.grasp)
                            : manipulation::PlanPlace(grasp_, spot, input.pose, target_, planner_, joints,
                                                      options_.grasp);
      })) {
    return;
  }
  // Nothing reachable from here: another bearing, then give up (the object stays stowed).
  if (++place_redocks_ <= 3) {
    const auto spot = manipulation::ChoosePlacementSpot(target_, occupied, target_.center +
                                                                                2.0 * Eigen::Vector2d(std::cos(bearing_ + 0.7 * place_redocks_),
                                                                                                      std::sin(bearing_ + 0.7 * place_redocks_)),
                                                        placement);
    if (spot) {
      const Eigen::Vector2d d = *spot - target_.center;
      StartDocking(std::atan2(d.y(), d.x()), input);
      staged_ = true;
      return;
    }
  }
  Finish(BehaviorState::kFailed, "no free spot on the target table the arm can reach" +
                                     (unverified.empty() ? std::string() : " and the scan confirms (" + unverified + ")") +
                                     "; the object stays stowed");
}

void TransferObjectsBehavior::MarkPlacedFallenOver(const perception::TableAnalysis& a) {
  const auto top_seen = [&](const Eigen::Vector2d& spot) {
    return CheckSpot(scan_cloud_, spot, target_.height, table_consistent_, options_.table_check).seen;
  };
  MarkFallenOver(a.objects, options_.verify_distance, options_.analysis.object, top_seen, &reports_);
}

void TransferObjectsBehavior::Verify(const TransferTickInput& input, const perception::TableAnalysis& a) {
  MarkPlacedFallenOver(a);
  const perception::ObjectModelOptions& model = options_.analysis.object;
  const bool set_down_lying = grasp_lying_ && !stood_up_;
  // Seen from one side a slightly tilted object looks upright; its top gives it away, but
  // only against a height measured standing: a length estimated lying is a centimetre off
  // (and one stood up is placed with its axis upright).
  const perception::PlacedObject placed =
      perception::FindPlacedObject(a.objects, spot_, options_.verify_distance,
                                   grasp_lying_ ? std::nullopt : std::optional<double>(grasp_.object_length), model);
  bool there = placed.seen;
  const bool standing = placed.standing;
  const perception::ObjectEstimate* nearest = nullptr;  // reported: within half the spot spacing
  for (const perception::ObjectEstimate& o : a.objects) {
    const double d = (o.center.head<2>() - spot_).norm();
    if (d < 0.5 * options_.placement.spacing && (!nearest || d < (nearest->center.head<2>() - spot_).norm())) nearest = &o;
  }
  // A lying object set down lying may roll off its spot: nearer this spot than any other.
  bool rolled = false;
  if (!there && set_down_lying && nearest && nearest->posture != perception::ObjectPosture::kStanding) {
    there = rolled = std::none_of(placed_.begin(), placed_.end(), [&](const Eigen::Vector2d& p) {
      return (nearest->center.head<2>() - p).norm() < (nearest->center.head<2>() - spot_).norm();
    });
  }
  placed_.push_back(spot_);
  ObjectTransferReport r;
  r.index = static_cast<int>(reports_.size()) + 1;
  r.moved = there;
  r.standing = standing;
  r.attempts = attempts_;
  r.spot = Eigen::Vector3d(spot_.x(), spot_.y(), target_.height);
  if (nearest) r.seen = ToObservedObject(*nearest, options_.analysis.object.base_size);
  if (!r.moved) {
    r.reason = "released, but the scan does not show it at its spot";
  } else if (!standing) {
    const auto rounded = [](double x) { return std::to_string(static_cast<int>(std::round(x))); };
    if (set_down_lying) {
      r.reason = "set down lying (picked lying, about " + rounded(1e3 * grasp_.object_length) +
                 " mm long; no spot where the arm could stand it up: " + stand_up_refusal_ + ")";
    } else if (placed.tilt >= model.max_standing_tilt) {
      r.reason = "at its spot, but tilted by about " + rounded(placed.tilt * 180.0 / std::numbers::pi) +
                 " deg (its top stands " + rounded(1e3 * (placed.top - grasp_.object_length)) +
                 " mm above the height picked)";
    } else {
      r.reason = "at its spot, but not standing (it tipped when released)";
    }
    if (stood_up_) r.reason = "stood up from lying; " + r.reason;
    if (rolled) r.reason += "; it rolled " + rounded(1e3 * (nearest->center.head<2>() - spot_).norm()) + " mm off its spot";
  }
  reports_.push_back(r);
  NextItem();
  place_redocks_ = 0;
  StartHome(input, false, ArmTask::kHome);
}

void TransferObjectsBehavior::ArmFinished(const TransferTickInput& input, bool ok, const std::string& error) {
  const ArmTask task = arm_task_;
  const size_t failed_step = sequence_ ? sequence_->step_index() : 0;
  const std::string failed_name = sequence_ ? sequence_->step_name() : std::string();
  sequence_.reset();
  arm_task_ = ArmTask::kNone;
  const JointVector& joints = input.sensors->arm.joints;
  switch (task) {
    case ArmTask::kPick:
      if (ok) {
        holding_ = true;
        // Front-on, the stow pose lies over the table: clear it and the objects left there,
        // from higher up when the move from the lift pose passes too near a neighbour.
        const manipulation::ArmWorld world =
            front_on_pick_ ? WorldAt(input.pose, source_, nudge_others_) : manipulation::ArmWorld{};
        const auto stow = manipulation::PlanStow(grasp_, planner_, joints, world, options_.grasp, options_.stow);
        if (!stow.ok) {
          // Set it back down the way it came up, and go on with the others.
          last_error_ = "no stow pose for the held object (" + stow.error + "): set back down where it was";
          StartHome(input, true, ArmTask::kSetBack, true);
          return;
        }
        std::vector<ArmStep> steps;
        ArmStep check;
        check.kind = ArmStep::Kind::kCheckHeld;
        check.name = "still held";
        check.grasp = grasp_;
        steps.push_back(TrajectoryStep("stow", stow.trajectory));
        steps.push_back(check);
        StartArm(ArmTask::kStow, std::move(steps));
        return;
      }
      last_error_ = error;
      StartHome(input, failed_name == "check hold", ArmTask::kRecover);
      return;
    case ArmTask::kStow:
      if (ok) {
        if (site_ == Site::kTarget && at_table_) {
          StartScan(ScanPurpose::kTarget, input);
          return;
        }
        if (front_on_pick_) {
          // Straight back out from the front-on dock before turning (a turn there sweeps the
          // base's corners over the rim).
          front_on_pick_ = false;
          const double radius = options_.dock.standoff + options_.around_offset;
          auto w = manipulation::AroundTable(source_, input.pose, input.pose, radius);
          w.resize(1);
          StartWaypoints(std::move(w), AfterWaypoints::kCarry, input);
          sub_phase_ = "carrying";
          return;
        }
        const auto spot = manipulation::ChoosePlacementSpot(target_, placed_, input.pose.head<2>(), options_.placement);
        const Eigen::Vector2d d = (spot ? *spot : input.pose.head<2>()) - target_.center;
        TravelTo(Site::kTarget, std::atan2(d.y(), d.x()));
        return;
      }
      holding_ = false;
      last_error_ = "dropped while stowing: " + error;
      StartHome(input, false, ArmTask::kRecover);
      return;
    case ArmTask::kPlace:
      if (ok) {
        holding_ = false;
        StartScan(ScanPurpose::kVerify, input);
        return;
      }
      if (failed_step > 2) {  // after the release
        holding_ = false;
        StartScan(ScanPurpose::kVerify, input);
        return;
      }
      if (++place_failures_ > 2) {
        Finish(BehaviorState::kFailed, "could not place the held object: " + error);
        return;
      }
      {
        const auto stow = manipulation::PlanStow(grasp_, planner_, joints, options_.grasp, options_.stow);
        if (!stow.ok) {
          Finish(BehaviorState::kFailed, "could not place the held object (" + error + ") nor stow it");
          return;
        }
        placed_.push_back(spot_);  // do not try that spot again
        StartArm(ArmTask::kStow, {TrajectoryStep("stow", stow.trajectory)});
      }
      return;
    case ArmTask::kHome: {
      // Back to the source for the next object.
      TravelTo(Site::kSource, source_bearing_);
      return;
    }
    case ArmTask::kRecover:
      if (attempts_ >= options_.max_attempts) {
        FailItem("not grasped after " + std::to_string(attempts_) + " attempts: " + last_error_);
      } else {
        retry_offset_ = RetryOffset(attempts_, options_.retry_bearing_step);
        redocks_ = 0;
      }
      if (front_on_pick_) {
        // Back round to a side-on dock; the scan there decides.
        front_on_pick_ = false;
        nudge_ = {};
        LeaveNudgeDock(input);
        return;
      }
      if (site_ == Site::kSource && at_table_) {
        StartScan(ScanPurpose::kSource, input);
      } else {
        TravelTo(Site::kSource, source_bearing_);
      }
      return;
    case ArmTask::kSetBack:
      holding_ = false;
      FailItem(ok ? last_error_ : last_error_ + ", but setting it back failed: " + error);
      if (front_on_pick_) {
        front_on_pick_ = false;
        nudge_ = {};
        LeaveNudgeDock(input);
      } else {
        StartScan(ScanPurpose::kSource, input);
      }
      return;
    case ArmTask::kNudge:
      if (!ok) last_error_ = "nudge: " + error;
      StartHome(input, false, ArmTask::kNudgeHome);
      return;
    case ArmTask::kNudgeHome:
      LeaveNudgeDock(input);
      return;
    case ArmTask::kCancelStow:
    case ArmTask::kNone:
      return;
  }
}

CommandFrame TransferObjectsBehavior::Tick(const TransferTickInput& input, const mapping::Mapper& mapper) {
  CommandFrame command;
  if (status_.state != BehaviorState::kRunning || input.sensors == nullptr) return command;
  const SensorFrame& sensors = *input.sensors;
  if (canceling_) {
    if (cancel_time_ < 0) {
      cancel_time_ = input.time;
      std::vector<ArmStep> steps;
      if (holding_) {
        const auto stow = manipulation::PlanStow(grasp_, planner_, sensors.arm.joints, options_.grasp, options_.stow);
        if (stow.ok) steps.push_back(TrajectoryStep("stow", stow.trajectory));
      } else if (JointDistance(sensors.arm.joints, options_.home) > 0.05) {
        steps.push_back(GripperStep("open", false));
        manipulation::ArmWorld world;
        world.robot = manipulation::RobotBody();
        if (at_table_) world = WorldAt(input.pose, table(site_));
        const auto move = planner_.JointMove(sensors.arm.joints, options_.home, world);
        if (move.ok) steps.push_back(TrajectoryStep("home", move.trajectory));
      }
      if (steps.empty()) {
        Finish(BehaviorState::kCanceled);
        return command;
      }
      StartArm(ArmTask::kCancelStow, std::move(steps));
    }
    const auto state = sequence_ ? sequence_->Tick(sensors, &command) : manipulation::SequenceState::kDone;
    if (state != manipulation::SequenceState::kRunning || input.time - cancel_time_ > options_.cancel_timeout) {
      sequence_.reset();
      Finish(BehaviorState::kCanceled);
    }
    command.base = {};
    return command;
  }
  if (options_.max_duration > 0 && input.time - status_.started > options_.max_duration) {
    Finish(BehaviorState::kFailed, "the transfer took longer than its time limit");
    return command;
  }
  switch (phase_) {
    case Phase::kPlanning:
      if (!start_checked_ && !options_.staging_offsets.empty()) {
        start_checked_ = true;
        // A base that starts at a table (an earlier mission stopped there) backs away from it
        // first, as after a dock: it stands in the table's lethal band, where a planned path
        // cannot lead it out.
        for (const Site s : {Site::kSource, Site::kTarget}) {
          const manipulation::TableEstimate& t = table(s);
          const double bearing = manipulation::DockBearingOf(t, input.pose, kinematics_.geometry());
          const Eigen::Vector3d staging = manipulation::StagingPose(t, bearing, options_.staging_offsets.front(),
                                                                    kinematics_.geometry(), options_.dock);
          if ((input.pose.head<2>() - t.center).norm() < (staging.head<2>() - t.center).norm()) {
            at_table_ = true;
            at_site_ = s;
            phase_ = Phase::kUndocking;
            phase_time_ = -1.0;
            sub_phase_ = "undocking";
            break;
          }
        }
        if (phase_ == Phase::kUndocking) break;
      }
      if (first_bearing_pending_) {
        first_bearing_pending_ = false;
        const Eigen::Vector2d d = input.pose.head<2>() - table(site_).center;
        bearing_ = std::atan2(d.y(), d.x());
      }
      if (input.time - last_plan_time_ < options_.replan_wait) break;
      last_plan_time_ = input.time;
      if (plans_ >= options_.max_plans || !PlanLeg(input, mapper)) {
        if (++plans_ > options_.max_plans) {
          Finish(BehaviorState::kFailed, std::string("no path to the ") + SiteName(site_ == Site::kSource) +
                                             " table; explore the house first");
        }
        break;
      }
      ++plans_;
      phase_ = Phase::kApproaching;
      if (!holding_) sub_phase_ = "approaching";
      break;
    case Phase::kApproaching: {
      const auto& costmap = mapper.costmap();
      const Eigen::Vector2d position = input.pose.head<2>();
      if (!planning::PathIsClear(costmap, follower_.path(), follower_.state().segment, position,
                                 options_.escape_radius)) {
        phase_ = Phase::kPlanning;
        break;
      }
      command.base = follower_.Compute(input.pose, input.previous, costmap.DistanceAt(position), input.dt);
      const double remaining = follower_.state().remaining;
      // The replan budget counts replans without progress: stuck_progress closer to the
      // staging pose than ever on this leg gives the leg its budget back.
      if (leg_best_ > 1e8) {
        leg_best_ = remaining;
      } else if (remaining < leg_best_ - options_.stuck_progress) {
        leg_best_ = remaining;
        plans_ = std::min(plans_, 1);
      }
      if (remaining < best_remaining_ - options_.stuck_progress) {
        best_remaining_ = remaining;
        progress_time_ = input.time;
      } else if (input.time - progress_time_ > options_.stuck_timeout) {
        phase_ = Phase::kPlanning;
        command.base = {};
      }
      if (follower_.state().goal_reached) {
        follower_.Clear();
        goal_.reset();
        ++plan_version_;
        command.base = {};
        StartDocking(bearing_, input);
        staged_ = false;
      }
      break;
    }
    case Phase::kUndocking: {
      const manipulation::TableEstimate& t = table(at_site_);
      const double bearing = manipulation::DockBearingOf(t, input.pose, kinematics_.geometry());
      if (phase_time_ < 0) {
        phase_time_ = input.time;
        undock_target_ = manipulation::StagingPose(t, bearing, options_.staging_offsets.front(),
                                                   kinematics_.geometry(), options_.dock);
      }
      const manipulation::DockErrorValue e = manipulation::DockError(input.pose, undock_target_);
      command.base = manipulation::DockVelocity(input.pose, undock_target_, options_.dock_control);
      if (e.distance < options_.undock_tolerance || input.time - phase_time_ > options_.dock_timeout) {
        command.base = {};
        at_table_ = false;
        phase_ = Phase::kPlanning;
      }
      break;
    }
    case Phase::kWaypoints: {
      if (waypoint_ >= waypoints_.size()) {
        WaypointsDone(input);
        break;
      }
      const bool last = waypoint_ + 1 == waypoints_.size();
      const Eigen::Vector3d& target = waypoints_[waypoint_];
      const manipulation::DockErrorValue e = manipulation::DockError(input.pose, target);
      const double score = e.distance + 0.3 * std::abs(e.yaw);
      if (score < dock_best_ - 0.005) {
        dock_best_ = score;
        dock_best_time_ = input.time;
      }
      const bool reached = last ? e.within(options_.dock_control) : e.distance < 0.03 && std::abs(e.yaw) < 0.05;
      if (reached || input.time - dock_best_time_ > options_.dock_stall_time) {
        ++waypoint_;
        dock_best_ = 1e9;
        dock_best_time_ = input.time;
        if (waypoint_ >= waypoints_.size()) {
          command.base = {};
          const bool still = std::hypot(input.measured.forward, input.measured.lateral) < options_.settle_speed &&
                             std::abs(input.measured.yaw_rate) < 0.05;
          if (!still) --waypoint_;  // wait for the base to stop at the last one
          else WaypointsDone(input);
          break;
        }
      }
      if (input.time - phase_time_ > 4 * options_.dock_timeout) {
        waypoint_ = waypoints_.size();
        break;
      }
      // Holding an object picked front-on, the base backs out gently: the pads squeeze across
      // the base's y axis, so only friction holds the object against x accelerations.
      command.base = manipulation::DockVelocity(input.pose, waypoints_[waypoint_],
                                                after_ == AfterWaypoints::kCarry ? options_.carry_control
                                                                                 : options_.dock_control);
      break;
    }
    case Phase::kDocking: {
      if (phase_time_ < 0) {
        phase_time_ = input.time;
        dock_best_time_ = input.time;
      }
      const manipulation::TableEstimate& t = table(site_);
      at_table_ = true;
      at_site_ = site_;
      Eigen::Vector3d target;
      manipulation::DockErrorValue e;
      if (!staged_) {
        target = staging_;
        e = manipulation::DockError(input.pose, staging_);
        if (e.distance < 0.03 && std::abs(e.yaw) < 0.05) staged_ = true;
      } else {
        const Eigen::Vector3d dock = manipulation::DockPose(t, bearing_, kinematics_.geometry(), options_.dock);
        target = manipulation::OrbitTarget(t, input.pose, bearing_, options_.dock_control, kinematics_.geometry(),
                                           options_.dock);
        e = manipulation::DockError(input.pose, dock);
      }
      const double score = e.distance + 0.3 * std::abs(e.yaw);
      if (score < dock_best_ - 0.005) {
        dock_best_ = score;
        dock_best_time_ = input.time;
      }
      const bool stalled = input.time - dock_best_time_ > options_.dock_stall_time;
      if (!staged_ && stalled) {
        staged_ = true;  // go in from here
        dock_best_ = 1e9;
        dock_best_time_ = input.time;
      } else if ((staged_ && (e.within(options_.dock_control) || stalled)) ||
                 input.time - phase_time_ > options_.dock_timeout) {
        command.base = {};
        const bool still = std::hypot(input.measured.forward, input.measured.lateral) < options_.settle_speed &&
                           std::abs(input.measured.yaw_rate) < 0.05;
        if (still) {
          StartScan(site_ == Site::kSource ? ScanPurpose::kSource : ScanPurpose::kTarget, input);
        }
        break;
      }
      command.base = manipulation::DockVelocity(input.pose, target, options_.dock_control);
      break;
    }
    case Phase::kScanning: {
      const int scans = 1 + static_cast<int>(options_.detail_pans.size());
      const bool wide = scan_index_ == 0;
      const double pan = base_pan_ + (wide ? 0.0 : options_.detail_pans[static_cast<size_t>(scan_index_ - 1)]);
      command.casing_pan = pan;
      if (scan_requested_) {
        if (sensors.depth) {
          clouds_.push_back({*sensors.depth, input.pose});
          scan_requested_ = false;
          ++scan_index_;
          phase_time_ = input.time;
          if (scan_index_ >= scans) Analyse(input, mapper);
        } else if (input.time - phase_time_ > options_.depth_timeout) {
          scan_requested_ = false;
          phase_time_ = input.time;
        }
      } else {
        const bool settled = std::abs(WrapAngle(sensors.casing_pan - pan)) < options_.pan_tolerance;
        const bool still = std::hypot(input.measured.forward, input.measured.lateral) < options_.settle_speed &&
                           std::abs(input.measured.yaw_rate) < 0.05;
        if ((settled && still) || input.time - phase_time_ > options_.pan_timeout) {
          command.depth_view_angle = wide ? options_.wide_view : options_.detail_view;
          scan_requested_ = true;
          phase_time_ = input.time;
        }
      }
      break;
    }
    case Phase::kArm: {
      if (!sequence_) break;
      const auto state = sequence_->Tick(sensors, &command);
      if (arm_task_ == ArmTask::kPlace && sequence_->step_index() > 2) holding_ = false;
      if (state != manipulation::SequenceState::kRunning) {
        const std::string error = sequence_->error();
        ArmFinished(input, state == manipulation::SequenceState::kDone, error);
      }
      break;
    }
    case Phase::kDone: break;
  }
  UpdateStatus();
  return command;
}

}  // namespace youbot::autonomy::missions
