#include "server/autonomy/manipulation/nudge_planner.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <numbers>
#include <optional>
#include <span>
#include <string>
#include <utility>

#include <Eigen/Geometry>

namespace youbot::autonomy::manipulation {
namespace {

constexpr double kPi = std::numbers::pi;
using perception::ObjectEstimate;
using perception::ObjectPosture;
using perception::ObjectShape;

// The pushed object as a box in the base frame (a cylinder as its bounding square).
struct PushedBox {
  Eigen::Vector3d center;
  Eigen::Vector3d half;
  double yaw;
};

// Distance from p to the yawed box (0 inside).
double DistanceToBox(const Eigen::Vector3d& p, const PushedBox& b) {
  const Eigen::Vector3d d = p - b.center;
  const double c = std::cos(b.yaw), s = std::sin(b.yaw);
  const Eigen::Vector3d local(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
  return (local.cwiseAbs() - b.half).cwiseMax(0.0).norm();
}

// True when the links (spheres of `link_radius` along them) and the palm of the arm at q keep
// `margin` from the pushed object. The finger pads are not checked: they cage the object on
// purpose.
bool ClearOfPushed(const ArmMotionPlanner& planner, const JointVector& q, const PushedBox& box, double link_radius,
                   double margin) {
  for (const ArmMotionPlanner::Probe& p : planner.Probes(q)) {
    if (p.arm_link && DistanceToBox(p.point, box) < link_radius + margin) return false;
  }
  // Points of the object's volume must stay outside the palm box (j5 frame, sim/models/youbot.xml).
  const Eigen::Isometry3d to_palm = planner.kinematics().Frames(q).j5.inverse();
  const Eigen::Vector3d lo(-0.022 - margin, -0.058 - margin, 0.006 - margin);
  const Eigen::Vector3d hi(0.022 + margin, 0.058 + margin, 0.030 + margin);
  const double c = std::cos(box.yaw), s = std::sin(box.yaw);
  constexpr int kN = 4;
  for (int i = 0; i <= kN; ++i) {
    for (int j = 0; j <= kN; ++j) {
      for (int k = 0; k <= kN; ++k) {
        const Eigen::Vector3d l = box.half.cwiseProduct(Eigen::Vector3d(2.0 * i / kN - 1, 2.0 * j / kN - 1, 2.0 * k / kN - 1));
        const Eigen::Vector3d w = box.center + Eigen::Vector3d(c * l.x() - s * l.y(), s * l.x() + c * l.y(), l.z());
        const Eigen::Vector3d pl = to_palm * w;
        if ((pl.array() > lo.array()).all() && (pl.array() < hi.array()).all()) return false;
      }
    }
  }
  return true;
}

// j1-only trajectory with a smoothstep timing law.
JointTrajectory TurnJ1(const JointVector& from, double angle, double speed, const MotionOptions& m) {
  JointTrajectory t;
  const double duration = std::max(m.min_duration, std::fabs(angle) / speed);
  const int n = std::max(1, static_cast<int>(std::ceil(duration / m.dt - 1e-9)));
  for (int k = 0; k <= n; ++k) {
    JointVector q = from;
    q[0] += angle * SmoothStep(static_cast<double>(k) / n);
    t.times.push_back(k * duration / n);
    t.points.push_back(q);
  }
  return t;
}

// The first of `aboves` the arm reaches (IK from `seed`) clear of `world`, and from there a
// straight lowering onto `start` that `reject` (a reason, or nullptr) does not refuse; nullopt
// with `reason` saying why the last one failed.
std::optional<std::pair<JointVector, MotionResult>> LowerOnto(
    const ArmKinematics& k, const ArmMotionPlanner& planner, std::span<const GripperPose> aboves,
    const GripperPose& start, const JointVector& seed, const IkOptions& ik, const ArmWorld& world,
    const std::function<const char*(const MotionResult&)>& reject, std::string& reason) {
  for (const GripperPose& above : aboves) {
    const IkResult qa = k.Solve(above, seed, ik);
    if (qa.status != IkStatus::kOk) {
      reason = std::string("above the object ") + ToString(qa.status);
      continue;
    }
    if (auto hit = planner.Collision(qa.best.q, world)) {
      reason = "before lowering the arm hits the " + *hit;
      continue;
    }
    MotionResult lowering = planner.CartesianMove(qa.best.q, start, world);
    if (!lowering.ok) {
      reason = "lowering: " + lowering.error;
      continue;
    }
    if (const char* why = reject(lowering)) {
      reason = why;
      continue;
    }
    return std::make_pair(qa.best.q, std::move(lowering));
  }
  return std::nullopt;
}

// Above the push start pose (its pitch and roll): straight up by approach_height, or (at the
// edge of the reach, where the arm cannot rise there) approach_in towards the robot along
// `azimuth` (base frame, from j1) and approach_rise up, the object sliding in between the pads.
std::array<GripperPose, 2> ApproachPoses(const GripperPose& start, double azimuth, const NudgeOptions& options) {
  const Eigen::Vector3d inward(-std::cos(azimuth), -std::sin(azimuth), 0.0);
  return {GripperPose{start.position + Eigen::Vector3d(0, 0, options.approach_height), start.pitch, start.roll},
          GripperPose{start.position + options.approach_in * inward + Eigen::Vector3d(0, 0, options.approach_rise),
                      start.pitch, start.roll}};
}

// The sweep from q_start, j1 turned by `sweep` (of sign `sign`): within j1's limits by
// `limit_margin`, and every pose, sweep_step apart, clear of the robot, the table and the
// other objects in `world`, the palm and links clear of the pushed object where
// `box_at(turned)` predicts it once j1 has turned by |turned|. The end pose, or nullopt with
// `reason`.
std::optional<JointVector> CheckSweep(const ArmMotionPlanner& planner, const ArmWorld& world,
                                      const NudgeOptions& options, double limit_margin, const JointVector& q_start,
                                      double sign, double sweep, const std::function<PushedBox(double)>& box_at,
                                      std::string& reason) {
  JointVector q_end = q_start;
  q_end[0] += sweep;
  if (!planner.kinematics().WithinLimits(q_end, limit_margin)) {
    reason = "the sweep goes beyond j1's limit";
    return std::nullopt;
  }
  std::string sweep_reason;
  const int steps = std::max(1, static_cast<int>(std::ceil(std::fabs(sweep) / options.sweep_step)));
  for (int i = 0; i <= steps && sweep_reason.empty(); ++i) {
    JointVector q = q_start;
    const double turned = std::fabs(sweep) * i / steps;
    q[0] += sign * turned;
    if (auto hit = planner.Collision(q, world)) sweep_reason = "the sweep hits the " + *hit;
    const PushedBox at = box_at(turned);
    if (sweep_reason.empty() && !ClearOfPushed(planner, q, at, options.link_radius, options.palm_clearance)) {
      sweep_reason = "the palm or the arm would touch the object while pushing";
    }
  }
  if (!sweep_reason.empty()) {
    reason = sweep_reason;
    return std::nullopt;
  }
  return q_end;
}

// Half the object's extent across a direction at angle `relative` to one of its faces.
double HalfExtent(const ObjectEstimate& o, double relative, double half) {
  if (o.shape == ObjectShape::kCylinder) return half;
  return half * (std::fabs(std::cos(relative)) + std::fabs(std::sin(relative)));
}

// The end of a sweep: j1 backs off (clear of the robot, the table and the others), the
// gripper rises lift_height straight up with the palm and links clear of the object where
// it is predicted; fills `plan` with every pose and trajectory. False with `reason` else.
bool FinishSweep(const ArmMotionPlanner& planner, const ArmWorld& world, const NudgeOptions& options,
                 const TableEstimate& table, double sign, double sweep, double pitch, double offset, double z,
                 const ObjectEstimate& expected, const PushedBox& at_end, const JointVector& q_above,
                 const JointTrajectory& lowering, const JointVector& q_start, const JointVector& q_end,
                 NudgePlan* plan, std::string* reason) {
  JointVector q_back = q_end;
  q_back[0] -= sign * options.back_off;
  if (auto hit = planner.Collision(q_back, world)) {
    *reason = "backing off hits the " + *hit;
    return false;
  }
  const GripperPose back_pose = planner.kinematics().Forward(q_back);
  const GripperPose lifted{back_pose.position + Eigen::Vector3d(0, 0, options.lift_height), back_pose.pitch,
                           back_pose.roll};
  const MotionResult lifting = planner.CartesianMove(q_back, lifted, world);
  if (!lifting.ok) {
    *reason = "lifting: " + lifting.error;
    return false;
  }
  for (const JointVector& q : lifting.trajectory.points) {
    if (!ClearOfPushed(planner, q, at_end, options.link_radius, options.palm_clearance)) {
      *reason = "lifting: the palm or the arm would touch the object";
      return false;
    }
  }
  const MotionOptions& m = planner.options();
  plan->ok = true;
  plan->reason.clear();
  plan->pitch = pitch;
  plan->offset = offset;
  plan->sweep = sweep;
  plan->push_height = z;
  plan->expected = expected;
  plan->expected_distance = (expected.center.head<2>() - table.center).norm();
  plan->q_above = q_above;
  plan->q_start = q_start;
  plan->q_end = q_end;
  plan->q_back = q_back;
  plan->q_lifted = lifting.trajectory.points.back();
  plan->lowering = lowering;
  plan->sweeping = TurnJ1(q_start, sweep, options.sweep_speed, m);
  plan->backing = TurnJ1(q_end, -sign * options.back_off, options.sweep_speed, m);
  plan->lifting = lifting.trajectory;
  return true;
}

// Front-on dock bearings nearest `own` first, `search` either side in `step`s: the first
// plan that works, else the one from `own`.
template <typename PlanAt>
NudgePlan SearchBearings(double own, double search, double step, PlanAt plan_at) {
  const int n = static_cast<int>(std::floor(search / step + 1e-9));
  NudgePlan first;
  for (int i = 0; i <= 2 * n; ++i) {
    const int k = (i + 1) / 2 * (i % 2 == 1 ? 1 : -1);
    NudgePlan plan = plan_at(WrapAngle(own + k * step));
    if (plan.ok) return plan;
    if (i == 0) first = std::move(plan);
  }
  return first;
}

}  // namespace

Eigen::Vector3d NudgeDockPose(const TableEstimate& table, double bearing, const NudgeOptions& options) {
  const Eigen::Vector2d ray(std::cos(bearing), std::sin(bearing));
  const Eigen::Vector2d base = table.center + (table.radius + options.dock_gap + options.base_front) * ray;
  return {base.x(), base.y(), WrapAngle(bearing + kPi)};
}

NudgePlan PlanNudge(const ObjectEstimate& object, std::span<const ObjectEstimate> others, const TableEstimate& table,
                    const Eigen::Vector3d& base_pose, const ArmMotionPlanner& planner, const JointVector& current,
                    const NudgeOptions& options, const GraspOptions& grasp, const DockOptions& dock) {
  NudgePlan plan;
  plan.base_pose = base_pose;
  if (object.posture != ObjectPosture::kStanding) {
    plan.reason = "only standing objects are nudged";
    return plan;
  }
  const ArmKinematics& k = planner.kinematics();
  const Eigen::Vector2d j1(k.geometry().j1[0], k.geometry().j1[1]);
  const Eigen::Vector3d o3 = MapToBase(base_pose, object.center);
  const Eigen::Vector2d rel = o3.head<2>() - j1;
  const double radius = rel.norm();
  const double azimuth = std::atan2(rel.y(), rel.x());
  const Eigen::Vector2d table_c = MapToBase(base_pose, {table.center.x(), table.center.y(), 0}).head<2>();
  const double h = object.height > 0 ? object.height : object.length;

  ArmWorld world;
  world.robot = RobotBody();
  world.tables.push_back({table_c, table.radius, table.height});
  for (const ObjectEstimate& other : others) {
    const Eigen::Vector3d c = MapToBase(base_pose, other.center);
    const double oh = other.height > 0 ? other.height : 0.05;
    world.boxes.push_back({"other object",
                           {c.x(), c.y(), table.height + oh / 2},
                           {options.object_half + options.object_margin, options.object_half + options.object_margin,
                            oh / 2 + options.object_margin},
                           other.yaw - base_pose.z()});
  }

  // The object must fit between the open pads at this azimuth.
  const double yaw_base = object.yaw - base_pose.z();
  const double across = HalfExtent(object, yaw_base - azimuth, options.object_half);
  if (across + options.cage_clearance > options.pad_inner) {
    plan.reason = "the object does not fit between the open pads from this side";
    return plan;
  }
  // The predicted object after the pushing pad has turned it about j1 by `theta`: centre on
  // the circle of `radius`, a face against the pad.
  const auto predicted = [&](double theta, double sign) {
    ObjectEstimate e = object;
    const double a = azimuth + sign * theta;
    const Eigen::Vector2d p = j1 + radius * Eigen::Vector2d(std::cos(a), std::sin(a));
    e.center = BaseToMap(base_pose, {p.x(), p.y(), object.center.z()});
    e.centroid = e.center;
    e.yaw = std::remainder(a + base_pose.z(), kPi / 2);
    return e;
  };
  const auto pushed_box = [&](const ObjectEstimate& e) {
    const Eigen::Vector3d c = MapToBase(base_pose, e.center);
    return PushedBox{{c.x(), c.y(), table.height + h / 2},
                     {options.object_half, options.object_half, h / 2},
                     e.shape == ObjectShape::kCylinder ? 0.0 : e.yaw - base_pose.z()};
  };
  const double outline = options.object_half * std::sqrt(2.0);
  // Once pushed, a face of the object lies against the trailing pad: its centre trails the
  // arm plane by this angle.
  const double lag = (options.pad_inner - options.object_half) / radius;

  std::string reason = "no sweep direction works";
  for (double sign : {1.0, -1.0}) {
    // The object's path: on the table, clear of the others, until far enough out.
    std::optional<double> theta_end;
    std::string path_reason;
    for (double theta = 0.0; theta <= options.max_sweep + 1e-9 && !theta_end && path_reason.empty();
         theta += options.sweep_step) {
      const ObjectEstimate e = predicted(theta, sign);
      const double d = (e.center.head<2>() - table.center).norm();
      if (d + outline > table.radius - options.rim_margin) path_reason = "the push would bring it too near the rim";
      for (const ObjectEstimate& other : others) {
        if (perception::FootprintGap(e, other) < options.min_clearance && path_reason.empty()) {
          path_reason = "another object is in the way";
        }
      }
      if (path_reason.empty() && d >= options.min_final_distance) theta_end = theta;
    }
    if (!theta_end) {
      reason = path_reason.empty() ? "the sweep range does not bring it far enough out" : path_reason;
      continue;
    }
    const ObjectEstimate expected = predicted(*theta_end, sign);
    if (options.check_graspable) {
      const Eigen::Vector3d grasp_dock = DockPose(table, DockBearing(table, expected, dock), k.geometry(), dock);
      const GraspPlan g = PlanGrasp(expected, grasp_dock, table, planner, current, grasp);
      if (!g.ok) {
        reason = "still not graspable where the push would leave it (" + g.reason + ")";
        continue;
      }
    }
    const double sweep = sign * (*theta_end + lag + options.sweep_extra);
    for (double pitch = options.min_pitch; pitch <= options.max_pitch + 1e-9; pitch += options.pitch_step) {
      const double drop = 0.0225 * std::fabs(std::cos(pitch)) + 0.011 * std::fabs(std::sin(pitch));
      const double z = table.height + options.tip_clearance + drop;
      for (double offset = options.min_offset; offset <= options.max_offset + 1e-9; offset += options.offset_step) {
        const double r = radius - offset;
        const GripperPose start{{j1.x() + r * std::cos(azimuth), j1.y() + r * std::sin(azimuth), z}, pitch, 0.0};
        const IkResult qs = k.Solve(start, current, GraspIk(grasp, false));
        if (qs.status != IkStatus::kOk) {
          reason = std::string("push pose ") + ToString(qs.status);
          continue;
        }
        const auto aboves = ApproachPoses(start, azimuth, options);
        const PushedBox at_start = pushed_box(object);
        const auto approach = LowerOnto(
            k, planner, aboves, start, qs.best.q, GraspIk(grasp, false), world,
            [&](const MotionResult& lowering) -> const char* {
              for (const JointVector& q : lowering.trajectory.points)
                if (!ClearOfPushed(planner, q, at_start, options.link_radius, options.palm_clearance))
                  return "lowering: the palm or the arm would touch the object";
              return nullptr;
            },
            reason);
        if (!approach) continue;
        const JointVector q_above = approach->first;
        const MotionResult& lowering = approach->second;
        const JointVector q_start = lowering.trajectory.points.back();
        const auto q_end = CheckSweep(
            planner, world, options, grasp.limit_margin, q_start, sign, sweep,
            [&](double turned) { return pushed_box(predicted(std::max(0.0, turned - lag), sign)); }, reason);
        if (!q_end) continue;
        if (FinishSweep(planner, world, options, table, sign, sweep, pitch, offset, z, expected, pushed_box(expected),
                        q_above, lowering.trajectory, q_start, *q_end, &plan, &reason)) {
          return plan;
        }
      }
    }
  }
  plan.reason = "no feasible nudge (" + reason + ")";
  return plan;
}

NudgePlan ChooseNudge(const ObjectEstimate& object, std::span<const ObjectEstimate> others, const TableEstimate& table,
                      const ArmMotionPlanner& planner, const JointVector& current, const NudgeOptions& options,
                      const GraspOptions& grasp, const DockOptions& dock) {
  const Eigen::Vector2d d = object.center.head<2>() - table.center;
  const double own = std::atan2(d.y(), d.x());
  return SearchBearings(own, options.bearing_search, options.bearing_step, [&](double bearing) {
    return PlanNudge(object, others, table, NudgeDockPose(table, bearing, options), planner, current, options, grasp,
                     dock);
  });
}

FrontGrasp ChooseFrontGrasp(const ObjectEstimate& object, std::span<const ObjectEstimate> others,
                            const TableEstimate& table, const ArmMotionPlanner& planner, const JointVector& current,
                            const NudgeOptions& options, const GraspOptions& grasp) {
  FrontGrasp out;
  const Eigen::Vector2d d = object.center.head<2>() - table.center;
  const double own = std::atan2(d.y(), d.x());
  const int n = static_cast<int>(std::floor(options.grasp_bearing_search / options.grasp_bearing_step + 1e-9));
  for (int i = 0; i <= 2 * n; ++i) {
    const int step = (i + 1) / 2 * (i % 2 == 1 ? 1 : -1);
    const double bearing = WrapAngle(own + step * options.grasp_bearing_step);
    const Eigen::Vector3d base = NudgeDockPose(table, bearing, options);
    GraspPlan g = PlanGrasp(object, base, table, planner, current, grasp);
    if (!g.ok) {
      if (i == 0) out.reason = g.reason;
      continue;
    }
    ArmWorld world = TableWorld(table, base);
    AddObjectBoxes(others, table, base, options.object_half, options.object_margin, &world);
    if (!GraspClearsWorld(g, world, planner)) {
      if (i == 0) out.reason = "the arm would hit another object";
      continue;
    }
    out.ok = true;
    out.reason.clear();
    out.bearing = bearing;
    out.base_pose = base;
    out.plan = std::move(g);
    return out;
  }
  if (out.reason.empty()) out.reason = "no front-on dock";
  out.reason = "no grasp from a front-on dock (" + out.reason + ")";
  return out;
}

namespace {

// The object turned about the j1 axis (base frame j1) by `angle`: centre, yaw and footprint.
ObjectEstimate TurnedAbout(const ObjectEstimate& object, const Eigen::Vector2d& j1_map, double angle) {
  ObjectEstimate e = object;
  const Eigen::Vector2d r = object.center.head<2>() - j1_map;
  const Eigen::Vector2d t = Eigen::Rotation2Dd(angle) * r;
  e.center.head<2>() = j1_map + t;
  e.centroid = e.center;
  e.yaw = object.yaw + angle;
  e.footprint_yaw = object.footprint_yaw + angle;
  const Eigen::Vector2d a = Eigen::Rotation2Dd(angle) * object.axis.head<2>();
  e.axis.head<2>() = a;
  return e;
}

// Half the object's footprint extent along a horizontal direction (base frame angle
// `direction`, the object's footprint yaw in the same frame).
double ExtentAlong(const ObjectEstimate& o, double direction, double footprint_yaw, double half) {
  if (o.posture == ObjectPosture::kStanding && o.shape == ObjectShape::kCylinder) return half;
  const double hl = o.posture == ObjectPosture::kStanding ? half : std::max(half, o.footprint.x() / 2);
  const double hw = o.posture == ObjectPosture::kStanding ? half : std::max(half, o.footprint.y() / 2);
  const double rel = direction - footprint_yaw;
  return hl * std::fabs(std::cos(rel)) + hw * std::fabs(std::sin(rel));
}

bool GraspableAt(const ObjectEstimate& e, std::span<const ObjectEstimate> others, const TableEstimate& table,
                 const ArmMotionPlanner& planner, const JointVector& current, const PushOptions& push,
                 const NudgeOptions& options, const GraspOptions& grasp, const DockOptions& dock) {
  const Eigen::Vector3d side = DockPose(table, DockBearing(table, e, dock), planner.kinematics().geometry(), dock);
  if (PlanGrasp(e, side, table, planner, current, grasp).ok) return true;
  NudgeOptions o = options;
  o.grasp_bearing_search = push.grasp_search;
  o.grasp_bearing_step = push.graspable_step * 2;
  return ChooseFrontGrasp(e, others, table, planner, current, o, grasp).ok;
}

}  // namespace

NudgePlan PlanPush(const ObjectEstimate& object, std::span<const ObjectEstimate> others, const TableEstimate& table,
                   const Eigen::Vector3d& base_pose, const ArmMotionPlanner& planner, const JointVector& current,
                   const PushOptions& push, const NudgeOptions& options, const GraspOptions& grasp,
                   const DockOptions& dock) {
  NudgePlan plan;
  plan.base_pose = base_pose;
  plan.closed_gripper = true;
  if (object.posture == ObjectPosture::kTilted) {
    plan.reason = "tilted objects are not pushed";
    return plan;
  }
  const ArmKinematics& k = planner.kinematics();
  const Eigen::Vector2d j1(k.geometry().j1[0], k.geometry().j1[1]);
  const Eigen::Vector2d j1_map = BaseToMap(base_pose, {j1.x(), j1.y(), 0}).head<2>();
  const Eigen::Vector3d o3 = MapToBase(base_pose, object.center);
  const Eigen::Vector2d rel = o3.head<2>() - j1;
  const double radius = rel.norm();
  const double azimuth = std::atan2(rel.y(), rel.x());
  const Eigen::Vector2d table_c = MapToBase(base_pose, {table.center.x(), table.center.y(), 0}).head<2>();
  const double h = object.height > 0 ? object.height : 2 * options.object_half;
  const bool lying = object.posture == ObjectPosture::kLying;
  const double fyaw = (lying ? object.footprint_yaw : object.yaw) - base_pose.z();

  ArmWorld world;
  world.robot = RobotBody();
  world.tables.push_back({table_c, table.radius, table.height});
  world.gripper_closed = true;
  AddObjectBoxes(others, table, base_pose, options.object_half, options.object_margin, &world);

  const double along = lying ? std::max(options.object_half, object.footprint.x() / 2) : options.object_half;
  const auto pushed_box = [&](const ObjectEstimate& e) {
    const Eigen::Vector3d c = MapToBase(base_pose, e.center);
    const double y = (lying ? e.footprint_yaw : e.yaw) - base_pose.z();
    return PushedBox{{c.x(), c.y(), table.height + h / 2},
                     {along, options.object_half, h / 2},
                     e.shape == ObjectShape::kCylinder && !lying ? 0.0 : y};
  };
  const double outline = std::hypot(along, options.object_half);
  std::vector<double> gap0;
  for (const ObjectEstimate& other : others) gap0.push_back(perception::FootprintGap(object, other));

  std::string reason = "no sweep direction works";
  for (double sign : {1.0, -1.0}) {
    // The pads sit behind the object (opposite the sweep direction) across the arm plane.
    if (lying && object.shape == ObjectShape::kCylinder &&
        std::fabs(std::remainder(azimuth + sign * kPi / 2 - fyaw, kPi)) > push.max_roll_angle) {
      reason = "a lying cylinder pushed across its axis rolls";
      continue;
    }
    const double extent = ExtentAlong(object, azimuth + sign * kPi / 2, fyaw, options.object_half);
    const double lead_contact = (push.pusher_half + extent) / radius;
    const double lead = (push.pusher_half + extent + push.lead_clearance) / radius;
    std::optional<double> theta_end;
    std::string path_reason;
    double next_check = 0.0;
    for (double theta = 0.0; theta <= push.max_sweep + 1e-9 && !theta_end && path_reason.empty();
         theta += options.sweep_step) {
      const ObjectEstimate e = TurnedAbout(object, j1_map, sign * theta);
      const double d = (e.center.head<2>() - table.center).norm();
      if (d + outline > table.radius - options.rim_margin) path_reason = "the push would bring it too near the rim";
      bool free = true;
      for (size_t i = 0; i < others.size() && path_reason.empty(); ++i) {
        const double gap = perception::FootprintGap(e, others[i]);
        if (gap < std::min(options.min_clearance, gap0[i] - push.shrink_tolerance)) {
          path_reason = "another object is in the way";
        }
        free = free && gap >= push.free_clearance;
      }
      const double d0 = (object.center.head<2>() - table.center).norm();
      if (path_reason.empty() && free && d >= d0 + push.min_outward && theta >= next_check) {
        next_check = theta + push.graspable_step;
        if (GraspableAt(e, others, table, planner, current, push, options, grasp, dock)) theta_end = theta;
      }
    }
    if (!theta_end) {
      reason = path_reason.empty() ? "the sweep range does not free it" : path_reason;
      continue;
    }
    const ObjectEstimate expected = TurnedAbout(object, j1_map, sign * *theta_end);
    const double sweep = sign * (*theta_end + (lead - lead_contact) + options.sweep_extra);
    for (double pitch = options.min_pitch; pitch <= push.max_pitch + 1e-9; pitch += options.pitch_step) {
      // The closed pads' and the palm's lowest points (sim/models/youbot.xml: palm centre
      // 39.5 mm behind the grasp centre, 12 mm thick, 58 mm half-width along the stroke).
      const double c = std::cos(pitch), sn = std::fabs(std::sin(pitch));
      const double pads = options.tip_clearance + 0.0225 * std::fabs(c) + 0.011 * sn;
      const double palm = push.palm_clearance + 0.0395 * c + 0.012 * std::fabs(c) + 0.058 * sn;
      const double z = table.height + std::max(pads, palm);
      for (double offset = options.min_offset; offset <= options.max_offset + 1e-9; offset += options.offset_step) {
        const double r = radius - offset;
        const double a0 = azimuth - sign * lead;
        const GripperPose start{{j1.x() + r * std::cos(a0), j1.y() + r * std::sin(a0), z}, pitch, kPi / 2};
        const IkResult qs = k.Solve(start, current, GraspIk(grasp, false));
        if (qs.status != IkStatus::kOk) {
          reason = std::string("push pose ") + ToString(qs.status);
          continue;
        }
        ArmWorld with_pushed = world;
        const PushedBox at_start = pushed_box(object);
        with_pushed.boxes.push_back({"pushed object", at_start.center, at_start.half, at_start.yaw});
        const auto aboves = ApproachPoses(start, a0, options);
        const auto approach = LowerOnto(
            k, planner, aboves, start, qs.best.q, GraspIk(grasp, false), with_pushed,
            [](const MotionResult&) -> const char* { return nullptr; }, reason);
        if (!approach) continue;
        const JointVector q_start = approach->second.trajectory.points.back();
        const auto q_end = CheckSweep(
            planner, world, options, grasp.limit_margin, q_start, sign, sweep,
            [&](double turned) {
              const double moved = std::clamp(turned - (lead - lead_contact), 0.0, *theta_end);
              return pushed_box(TurnedAbout(object, j1_map, sign * moved));
            },
            reason);
        if (!q_end) continue;
        if (FinishSweep(planner, world, options, table, sign, sweep, pitch, offset, z, expected, pushed_box(expected),
                        approach->first, approach->second.trajectory, q_start, *q_end, &plan, &reason)) {
          return plan;
        }
      }
    }
  }
  plan.reason = "no feasible push (" + reason + ")";
  return plan;
}

NudgePlan ChoosePush(const ObjectEstimate& object, std::span<const ObjectEstimate> others, const TableEstimate& table,
                     const ArmMotionPlanner& planner, const JointVector& current, const PushOptions& push,
                     const NudgeOptions& options, const GraspOptions& grasp, const DockOptions& dock) {
  const Eigen::Vector2d d = object.center.head<2>() - table.center;
  const double own = std::atan2(d.y(), d.x());
  return SearchBearings(own, options.bearing_search, push.graspable_step, [&](double bearing) {
    return PlanPush(object, others, table, NudgeDockPose(table, bearing, options), planner, current, push, options,
                    grasp, dock);
  });
}

std::vector<ArmStep> NudgeSteps(const NudgePlan& plan, const JointTrajectory& to_above) {
  const auto trajectory = [](std::string name, const JointTrajectory& t) {
    ArmStep s;
    s.kind = ArmStep::Kind::kTrajectory;
    s.name = std::move(name);
    s.trajectory = t;
    return s;
  };
  ArmStep open;
  open.kind = ArmStep::Kind::kGripper;
  open.name = plan.closed_gripper ? "close" : "open";
  open.close = plan.closed_gripper;
  return {open,
          trajectory("to above the object", to_above),
          trajectory("lower beside", plan.lowering),
          trajectory("sweep", plan.sweeping),
          trajectory("back off", plan.backing),
          trajectory("lift", plan.lifting)};
}

}  // namespace youbot::autonomy::manipulation

namespace youbot::autonomy::manipulation {
namespace {

// An object as the j1 axis sees it (base frame): its circle about j1 and its extents.
struct SweptObject {
  double rho = 0.0;         // m from the j1 axis
  double progress = 0.0;    // rad, its azimuth from j1 times the sweep's sign
  double radial = 0.0;      // m, half extent along the ray from j1
  double tangential = 0.0;  // m, half extent across it
  double outline = 0.0;     // m, centre to the farthest point of the footprint
};

double FootprintYaw(const ObjectEstimate& o) {
  return o.posture == ObjectPosture::kStanding ? o.yaw : o.footprint_yaw;
}

// Distance from a point (map xy) to an object's footprint (0 inside).
double DistanceToFootprint(const Eigen::Vector2d& p, const ObjectEstimate& o, double half) {
  const Eigen::Vector2d d = p - o.center.head<2>();
  if (o.posture == ObjectPosture::kStanding && o.shape == ObjectShape::kCylinder) return std::max(0.0, d.norm() - half);
  const bool standing = o.posture == ObjectPosture::kStanding;
  const double hl = standing ? half : std::max(half, o.footprint.x() / 2);
  const double hw = standing ? half : std::max(half, o.footprint.y() / 2);
  const Eigen::Vector2d l = Eigen::Rotation2Dd(-FootprintYaw(o)) * d;
  return Eigen::Vector2d(std::max(0.0, std::fabs(l.x()) - hl), std::max(0.0, std::fabs(l.y()) - hw)).norm();
}

// The objects' progress once the pads, on the circle of `radius`, have reached progress
// `pads`: each carried one contact width ahead of the pads or of a carried object whose
// radial extent overlaps its own by more than (1 - overlap) of the two half extents
// (`order`: ascending progress before the sweep).
std::vector<double> Carry(std::span<const SweptObject> objects, std::span<const int> order, double radius,
                          double pads, double overlap, const ClusterSweepOptions& options,
                          std::vector<bool>* carried) {
  std::vector<double> t(objects.size());
  carried->assign(objects.size(), false);
  for (size_t i = 0; i < objects.size(); ++i) t[i] = objects[i].progress;
  for (size_t oi = 0; oi < order.size(); ++oi) {
    const int i = order[oi];
    const SweptObject& b = objects[i];
    const auto push_to = [&](double need) {
      if (need > t[i]) {
        t[i] = need;
        (*carried)[i] = true;
      }
    };
    if (std::fabs(b.rho - radius) < overlap * (options.pusher_half + b.radial)) {
      push_to(pads + (options.pusher_half + b.tangential) / b.rho);
    }
    for (size_t oj = 0; oj < oi; ++oj) {
      const int j = order[oj];
      const SweptObject& a = objects[j];
      if (!(*carried)[j] || std::fabs(a.rho - b.rho) >= overlap * (a.radial + b.radial)) continue;
      push_to(t[j] + (a.tangential + b.tangential) / (0.5 * (a.rho + b.rho)));
    }
  }
  return t;
}

// The objects as the j1 axis of the base at `base_pose` sees them for a sweep of `sign`,
// and their order by progress before the sweep.
struct SweptView {
  std::vector<SweptObject> objects;
  std::vector<int> order;
};
SweptView ViewFromJ1(std::span<const ObjectEstimate> objects, const Eigen::Vector3d& base_pose,
                     const Eigen::Vector2d& j1, double sign, double half) {
  SweptView v;
  for (const ObjectEstimate& o : objects) {
    const Eigen::Vector2d rel = MapToBase(base_pose, o.center).head<2>() - j1;
    const double azimuth = std::atan2(rel.y(), rel.x());
    const double fyaw = FootprintYaw(o) - base_pose.z();
    SweptObject s;
    s.rho = rel.norm();
    s.progress = sign * azimuth;
    s.radial = ExtentAlong(o, azimuth, fyaw, half);
    s.tangential = ExtentAlong(o, azimuth + kPi / 2, fyaw, half);
    s.outline = o.posture == ObjectPosture::kStanding && o.shape == ObjectShape::kCylinder
                    ? half
                    : std::hypot(ExtentAlong(o, fyaw, fyaw, half), ExtentAlong(o, fyaw + kPi / 2, fyaw, half));
    v.objects.push_back(s);
  }
  v.order.resize(objects.size());
  for (size_t i = 0; i < v.order.size(); ++i) v.order[i] = static_cast<int>(i);
  std::sort(v.order.begin(), v.order.end(),
            [&](int a, int b) { return v.objects[a].progress < v.objects[b].progress; });
  return v;
}

struct SweepCandidate {
  Eigen::Vector3d base_pose = Eigen::Vector3d::Zero();
  double sign = 1.0;
  double radius = 0.0;
  double start = 0.0;  // pads' progress, rad
  double end = 0.0;
  double score = 0.0;
  int head = -1;       // the first object the pads meet
};

// Every candidate sweep from `base_pose` whose score reaches min_gain.
void SweepCandidates(std::span<const ObjectEstimate> objects, const TableEstimate& table,
                     const Eigen::Vector3d& base_pose, const ArmGeometry& arm, const ClusterSweepOptions& sweep,
                     const NudgeOptions& options, std::vector<SweepCandidate>* out) {
  const Eigen::Vector2d j1(arm.j1[0], arm.j1[1]);
  const Eigen::Vector2d j1_map = BaseToMap(base_pose, {j1.x(), j1.y(), 0}).head<2>();
  const double half = options.object_half;
  for (double sign : {1.0, -1.0}) {
    const SweptView view = ViewFromJ1(objects, base_pose, j1, sign, half);
    const std::vector<SweptObject>& swept = view.objects;
    const std::vector<int>& order = view.order;
    for (double r = sweep.min_radius; r <= sweep.max_radius + 1e-9; r += sweep.radius_step) {
      SweepCandidate c;
      c.base_pose = base_pose;
      c.sign = sign;
      c.radius = r;
      c.start = 1e9;
      for (size_t i = 0; i < swept.size(); ++i) {
        const SweptObject& s = swept[i];
        if (std::fabs(s.rho - r) >= sweep.pusher_half + s.radial) continue;
        const double before = s.progress - (sweep.pusher_half + s.tangential + sweep.lead_clearance) / s.rho;
        if (before < c.start) {
          c.start = before;
          c.head = static_cast<int>(i);
        }
      }
      if (c.head < 0) continue;
      const double a0 = sign * c.start;
      const Eigen::Vector2d pads_map = BaseToMap(base_pose, {j1.x() + r * std::cos(a0), j1.y() + r * std::sin(a0), 0}).head<2>();
      bool free = (pads_map - table.center).norm() < table.radius;
      for (size_t i = 0; i < objects.size() && free; ++i) {
        if (static_cast<int>(i) == c.head) continue;
        free = DistanceToFootprint(pads_map, objects[i], half) >= sweep.pusher_half + sweep.start_clearance;
      }
      if (!free) continue;
      std::vector<bool> carried;
      const auto distance_after = [&](const std::vector<double>& t, size_t i) {
        const double turned = sign * (t[i] - swept[i].progress);
        const Eigen::Vector2d p = j1_map + Eigen::Rotation2Dd(turned) * (objects[i].center.head<2>() - j1_map);
        return (p - table.center).norm();
      };
      for (double pads = c.start + sweep.angle_step; pads <= c.start + sweep.max_sweep + 1e-9; pads += sweep.angle_step) {
        // Safety on every contact that may carry; the score on the ones that surely do.
        const std::vector<double> t = Carry(swept, order, r, pads, 1.0, sweep, &carried);
        bool on_table = true;
        for (size_t i = 0; i < swept.size() && on_table; ++i) {
          if (carried[i]) on_table = distance_after(t, i) + swept[i].outline <= table.radius - sweep.rim_margin;
        }
        if (!on_table) break;
        const std::vector<double> sure = Carry(swept, order, r, pads, sweep.sure_overlap, sweep, &carried);
        double score = 0.0;
        for (size_t i = 0; i < swept.size(); ++i) {
          if (!carried[i]) continue;
          const double d0 = (objects[i].center.head<2>() - table.center).norm();
          score += std::min(distance_after(sure, i), sweep.reach_distance) - std::min(d0, sweep.reach_distance);
        }
        if (score > c.score) {
          c.score = score;
          c.end = pads;
        }
      }
      if (c.score >= sweep.min_gain) out->push_back(c);
    }
  }
}

// The arm for a candidate: lowering, sweep, back off and lift; fills `plan` (false with
// `reason` when no pitch works).
bool PlanSweepArm(const SweepCandidate& c, std::span<const ObjectEstimate> objects, const TableEstimate& table,
                  const ArmMotionPlanner& planner, const JointVector& current, const ClusterSweepOptions& sweep,
                  const PushOptions& push, const NudgeOptions& options, const GraspOptions& grasp, NudgePlan* plan,
                  std::string* reason) {
  const ArmKinematics& k = planner.kinematics();
  const Eigen::Vector2d j1(k.geometry().j1[0], k.geometry().j1[1]);
  const Eigen::Vector2d j1_map = BaseToMap(c.base_pose, {j1.x(), j1.y(), 0}).head<2>();
  const double half = options.object_half;
  // The prediction again, for the carried set and the head's path.
  const SweptView view = ViewFromJ1(objects, c.base_pose, j1, c.sign, half);
  const std::vector<SweptObject>& swept = view.objects;
  const std::vector<int>& order = view.order;
  const auto predicted = [&](double pads, std::vector<bool>* carried) {
    const std::vector<double> t = Carry(swept, order, c.radius, pads, 1.0, sweep, carried);
    std::vector<ObjectEstimate> out;
    for (size_t i = 0; i < objects.size(); ++i) {
      out.push_back(TurnedAbout(objects[i], j1_map, c.sign * (t[i] - swept[i].progress)));
    }
    return out;
  };
  std::vector<bool> carried;
  const std::vector<ObjectEstimate> at_end = predicted(c.end, &carried);
  const ObjectEstimate& head = objects[c.head];
  const bool head_lying = head.posture != ObjectPosture::kStanding;
  const double h = head.height > 0 ? head.height : 2 * half;
  const auto head_box = [&](const ObjectEstimate& e) {
    const Eigen::Vector3d centre = MapToBase(c.base_pose, e.center);
    const double along = head_lying ? std::max(half, e.footprint.x() / 2) : half;
    return PushedBox{{centre.x(), centre.y(), table.height + h / 2},
                     {along, half, h / 2},
                     e.shape == ObjectShape::kCylinder && !head_lying ? 0.0 : FootprintYaw(e) - c.base_pose.z()};
  };

  ArmWorld base_world = TableWorld(table, c.base_pose);
  base_world.gripper_closed = true;
  ArmWorld lowering_world = base_world;
  AddObjectBoxes(objects, table, c.base_pose, half, 0.0, &lowering_world);
  std::vector<ObjectEstimate> still;
  for (size_t i = 0; i < objects.size(); ++i) {
    if (!carried[i]) still.push_back(objects[i]);
  }
  ArmWorld sweep_world = base_world;
  AddObjectBoxes(still, table, c.base_pose, half, options.object_margin, &sweep_world);

  const double a0 = c.sign * c.start;
  const double turn = c.sign * (c.end - c.start);
  for (double pitch = options.min_pitch; pitch <= push.max_pitch + 1e-9; pitch += options.pitch_step) {
    const double cp = std::cos(pitch), sp = std::fabs(std::sin(pitch));
    const double pads = options.tip_clearance + 0.0225 * std::fabs(cp) + 0.011 * sp;
    const double palm = push.palm_clearance + 0.0395 * cp + 0.012 * std::fabs(cp) + 0.058 * sp;
    const double z = table.height + std::max(pads, palm);
    const GripperPose start{{j1.x() + c.radius * std::cos(a0), j1.y() + c.radius * std::sin(a0), z}, pitch, kPi / 2};
    const IkResult qs = k.Solve(start, current, GraspIk(grasp, false));
    if (qs.status != IkStatus::kOk) {
      *reason = std::string("sweep start ") + ToString(qs.status);
      continue;
    }
    const auto aboves = ApproachPoses(start, a0, options);
    const auto approach = LowerOnto(
        k, planner, aboves, start, qs.best.q, GraspIk(grasp, false), lowering_world,
        [](const MotionResult&) -> const char* { return nullptr; }, *reason);
    if (!approach) continue;
    const JointVector q_start = approach->second.trajectory.points.back();
    const auto q_end = CheckSweep(
        planner, sweep_world, options, grasp.limit_margin, q_start, c.sign, turn,
        [&](double turned) {
          std::vector<bool> unused;
          return head_box(predicted(c.start + turned, &unused)[c.head]);
        },
        *reason);
    if (!q_end) continue;
    int best = c.head;
    double gain = -1e9;
    for (size_t i = 0; i < objects.size(); ++i) {
      if (!carried[i]) continue;
      const double g = (at_end[i].center.head<2>() - table.center).norm() -
                       (objects[i].center.head<2>() - table.center).norm();
      if (g > gain) {
        gain = g;
        best = static_cast<int>(i);
      }
    }
    if (FinishSweep(planner, sweep_world, options, table, c.sign, turn, pitch, 0.0, z, at_end[best],
                    head_box(at_end[c.head]), approach->first, approach->second.trajectory, q_start, *q_end, plan,
                    reason)) {
      plan->base_pose = c.base_pose;
      plan->closed_gripper = true;
      plan->carried.clear();
      for (size_t i = 0; i < objects.size(); ++i) {
        if (carried[i]) plan->carried.push_back(at_end[i]);
      }
      return true;
    }
  }
  return false;
}

NudgePlan BestSweep(std::span<const ObjectEstimate> objects, const TableEstimate& table,
                    std::vector<SweepCandidate> candidates, const ArmMotionPlanner& planner, const JointVector& current,
                    const ClusterSweepOptions& sweep, const PushOptions& push, const NudgeOptions& options,
                    const GraspOptions& grasp) {
  NudgePlan plan;
  plan.closed_gripper = true;
  if (candidates.empty()) {
    plan.reason = "no cluster sweep gains anything";
    return plan;
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const SweepCandidate& a, const SweepCandidate& b) { return a.score > b.score; });
  std::string reason = "no arm motion for a cluster sweep";
  const size_t n = std::min(candidates.size(), static_cast<size_t>(std::max(0, sweep.max_arm_checks)));
  for (size_t i = 0; i < n; ++i) {
    if (PlanSweepArm(candidates[i], objects, table, planner, current, sweep, push, options, grasp, &plan, &reason)) {
      return plan;
    }
  }
  plan.ok = false;
  plan.base_pose = candidates.front().base_pose;
  plan.reason = "no feasible cluster sweep (" + reason + ")";
  return plan;
}

}  // namespace

NudgePlan PlanClusterSweep(std::span<const ObjectEstimate> objects, const TableEstimate& table,
                           const Eigen::Vector3d& base_pose, const ArmMotionPlanner& planner,
                           const JointVector& current, const ClusterSweepOptions& sweep, const PushOptions& push,
                           const NudgeOptions& options, const GraspOptions& grasp) {
  std::vector<SweepCandidate> candidates;
  SweepCandidates(objects, table, base_pose, planner.kinematics().geometry(), sweep, options, &candidates);
  NudgePlan plan = BestSweep(objects, table, std::move(candidates), planner, current, sweep, push, options, grasp);
  if (!plan.ok) plan.base_pose = base_pose;
  return plan;
}

NudgePlan ChooseClusterSweep(std::span<const ObjectEstimate> objects, const TableEstimate& table,
                             std::span<const double> bearings, const ArmMotionPlanner& planner,
                             const JointVector& current, const ClusterSweepOptions& sweep, const PushOptions& push,
                             const NudgeOptions& options, const GraspOptions& grasp) {
  std::vector<SweepCandidate> candidates;
  for (double bearing : bearings) {
    SweepCandidates(objects, table, NudgeDockPose(table, bearing, options), planner.kinematics().geometry(), sweep,
                    options, &candidates);
  }
  return BestSweep(objects, table, std::move(candidates), planner, current, sweep, push, options, grasp);
}

}  // namespace youbot::autonomy::manipulation
