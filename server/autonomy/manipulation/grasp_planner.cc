#include "server/autonomy/manipulation/grasp_planner.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace youbot::autonomy::manipulation {
namespace {

constexpr double kPi = std::numbers::pi;
using perception::ObjectEstimate;
using perception::ObjectPosture;
using perception::ObjectShape;

Eigen::Matrix3d RotZ(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

// The object in the base frame: centre, axis, and a frame whose z is the axis (x along a
// box face normal for standing boxes).
struct ObjectInBase {
  Eigen::Vector3d center;
  Eigen::Vector3d axis;
  Eigen::Matrix3d frame;
  double length;
  double top;  // z of the highest point
};

ObjectInBase ToBase(const ObjectEstimate& o, const Eigen::Vector3d& base_pose, const TableEstimate& table) {
  ObjectInBase b;
  b.center = MapToBase(base_pose, o.center);
  const Eigen::Matrix3d r = RotZ(-base_pose.z());
  b.axis = (r * o.axis).normalized();
  if (o.posture == ObjectPosture::kStanding) {
    b.axis = Eigen::Vector3d::UnitZ();
    b.frame = RotZ(o.yaw - base_pose.z());
    b.length = o.height;
    b.top = table.height + o.height;
  } else {
    const Eigen::Vector3d z = b.axis;
    Eigen::Vector3d x = Eigen::Vector3d::UnitZ().cross(z);
    if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitX();
    x.normalize();
    b.frame.col(0) = x;
    b.frame.col(1) = z.cross(x);
    b.frame.col(2) = z;
    b.length = o.length > 0 ? o.length : o.height;
    b.top = table.height + o.height;
  }
  return b;
}

// Corner points of the palm box in the base frame.
std::vector<Eigen::Vector3d> PalmPoints(const ArmKinematics& k, const JointVector& q) {
  const Eigen::Isometry3d j5 = k.Frames(q).j5;
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < 8; ++i) {
    out.push_back(j5 * Eigen::Vector3d((i & 1) ? 0.022 : -0.022, (i & 2) ? 0.058 : -0.058, (i & 4) ? 0.030 : 0.006));
  }
  // Edge midpoints of the palm face toward the fingers.
  out.push_back(j5 * Eigen::Vector3d(0.022, 0.0, 0.030));
  out.push_back(j5 * Eigen::Vector3d(-0.022, 0.0, 0.030));
  out.push_back(j5 * Eigen::Vector3d(0.0, 0.0, 0.030));
  return out;
}

// True when p is within `margin` of the object's volume.
bool InsideObject(const Eigen::Vector3d& p, const ObjectInBase& o, bool round, double half, double margin) {
  const Eigen::Vector3d l = o.frame.transpose() * (p - o.center);
  const double along = std::fabs(l.z()) - o.length / 2;
  if (along > margin) return false;
  const double across = round ? std::hypot(l.x(), l.y()) : std::max(std::fabs(l.x()), std::fabs(l.y()));
  return across < half + margin;
}

struct Candidate {
  GraspKind kind;
  GripperPose grasp;
  GripperPose pre;
};

}  // namespace

IkOptions GraspIk(const GraspOptions& options, bool holding) {
  IkOptions o;
  o.limit_margin = options.limit_margin;
  o.allow_flip = options.allow_flip;
  o.roll_symmetric = !holding;
  return o;
}

const char* ToString(GraspKind kind) { return kind == GraspKind::kTopDown ? "top-down" : "side"; }

Eigen::Vector3d MapToBase(const Eigen::Vector3d& base_pose, const Eigen::Vector3d& p) {
  const double c = std::cos(base_pose.z()), s = std::sin(base_pose.z());
  const double dx = p.x() - base_pose.x(), dy = p.y() - base_pose.y();
  return {c * dx + s * dy, -s * dx + c * dy, p.z()};
}

Eigen::Vector3d BaseToMap(const Eigen::Vector3d& base_pose, const Eigen::Vector3d& p) {
  const double c = std::cos(base_pose.z()), s = std::sin(base_pose.z());
  return {base_pose.x() + c * p.x() - s * p.y(), base_pose.y() + s * p.x() + c * p.y(), p.z()};
}

Eigen::Vector3d DockPose(const TableEstimate& table, double bearing, const ArmGeometry& arm,
                         const DockOptions& options) {
  const double yaw = WrapAngle(bearing + kPi / 2);  // left side (+y) faces the centre
  const Eigen::Vector2d ray(std::cos(bearing), std::sin(bearing));
  const Eigen::Vector2d heading(std::cos(yaw), std::sin(yaw));
  const Eigen::Vector2d j1 = table.center + options.standoff * ray;
  const Eigen::Vector2d base = j1 - arm.j1[0] * heading;
  return {base.x(), base.y(), yaw};
}

double DockBearing(const TableEstimate& table, const ObjectEstimate& object, const DockOptions& options) {
  const Eigen::Vector2d xy = object.center.head<2>();
  const double own = std::atan2(xy.y() - table.center.y(), xy.x() - table.center.x());
  if (object.shape == ObjectShape::kCylinder && object.posture == ObjectPosture::kStanding) return own;
  // Normals the pads should face (map frame, horizontal).
  std::vector<Eigen::Vector2d> normals;
  if (object.posture == ObjectPosture::kStanding) {
    normals = {{std::cos(object.yaw), std::sin(object.yaw)}, {-std::sin(object.yaw), std::cos(object.yaw)}};
  } else {
    const Eigen::Vector2d axis = object.axis.head<2>().normalized();
    normals = {{-axis.y(), axis.x()}};
  }
  double best = own, best_cost = 1e18;
  const int n = static_cast<int>(std::ceil(options.bearing_search / options.bearing_step));
  for (int i = -n; i <= n; ++i) {
    const double bearing = own + i * options.bearing_step;
    const Eigen::Vector2d j1 = table.center + options.standoff * Eigen::Vector2d(std::cos(bearing), std::sin(bearing));
    const Eigen::Vector2d u = (xy - j1).normalized();
    double misalignment = 1.0;
    for (const Eigen::Vector2d& normal : normals) misalignment = std::min(misalignment, std::fabs(normal.dot(u)));
    // Aligned bearings cost only their distance from the object's own; others far more.
    const double cost = std::fabs(i * options.bearing_step) +
                        (std::asin(misalignment) > options.alignment_tolerance ? 10.0 + misalignment : 0.0);
    if (cost < best_cost) {
      best_cost = cost;
      best = bearing;
    }
  }
  return WrapAngle(best);
}

ArmWorld TableWorld(const TableEstimate& table, const Eigen::Vector3d& base_pose) {
  ArmWorld world;
  world.robot = RobotBody();
  world.tables.push_back({MapToBase(base_pose, {table.center.x(), table.center.y(), 0}).head<2>(), table.radius,
                          table.height});
  return world;
}

GraspPlan PlanGrasp(const ObjectEstimate& object, const Eigen::Vector3d& base_pose, const TableEstimate& table,
                    const ArmMotionPlanner& planner, const JointVector& current, const GraspOptions& options) {
  GraspPlan plan;
  const ArmKinematics& k = planner.kinematics();
  if (object.posture == ObjectPosture::kTilted) {
    plan.reason = "the object is tilted; it must be nudged upright or apart first";
    return plan;
  }
  const ObjectInBase o = ToBase(object, base_pose, table);
  plan.width = options.base_size;
  plan.object_length = o.length;
  plan.opening_needed = options.base_size + 2 * options.opening_margin;
  if (plan.opening_needed > options.max_opening) {
    plan.reason = "the object is wider than the open gripper";
    return plan;
  }
  ArmWorld world = TableWorld(table, base_pose);
  const bool standing = object.posture == ObjectPosture::kStanding;

  // Closing directions (base frame, horizontal).
  std::vector<Eigen::Vector3d> closings;
  if (standing) {
    closings.push_back(o.frame.col(0));
    if (object.shape != ObjectShape::kCylinder) closings.push_back(o.frame.col(1));
  } else {
    closings.push_back(Eigen::Vector3d::UnitZ().cross(o.axis).normalized());
  }

  // Top-down candidates, pitch nearest the preferred one first.
  std::vector<double> pitches;
  for (double p = options.min_top_pitch; p <= kPi + 1e-9; p += options.pitch_step) pitches.push_back(std::min(p, kPi));
  if (pitches.empty() || pitches.back() < kPi - 1e-9) pitches.push_back(kPi);
  std::stable_sort(pitches.begin(), pitches.end(), [&](double a, double b) {
    return std::fabs(a - options.preferred_pitch) < std::fabs(b - options.preferred_pitch);
  });
  std::vector<Candidate> candidates;
  for (double pitch : pitches) {
    // Grasp centre: grip_depth below the top (a lying object: lying_grip above its middle,
    // where a cylinder is widest and the pads cover most of a box's side faces), fingertips
    // clear of the table.
    const double tip_drop = options.pad_half_length * std::fabs(std::cos(pitch)) +
                            options.pad_half_width * std::fabs(std::sin(pitch));
    const double grip = standing ? o.top - options.grip_depth : 0.5 * (o.top + table.height) + options.lying_grip;
    const double z = std::max(grip, table.height + options.tip_clearance + tip_drop);
    if (z > o.top - 0.004) continue;  // too short to grip
    // Lying objects may be gripped off their middle along the axis, so a pitched palm
    // clears the part of the object under it.
    std::vector<double> offsets = {0.0};
    if (!standing) {
      for (double d : {0.015, 0.025, 0.035}) {
        if (d <= o.length / 2 - options.pad_half_width - 0.004) {
          offsets.push_back(-d);
          offsets.push_back(d);
        }
      }
    }
    for (double offset : offsets) {
      const Eigen::Vector3d along_axis = offset * Eigen::Vector3d(o.axis.x(), o.axis.y(), 0.0);
      const Eigen::Vector3d p(o.center.x() + along_axis.x(), o.center.y() + along_axis.y(), z);
      std::vector<std::pair<double, double>> rolls;  // |roll|, roll
      if (standing && object.shape == ObjectShape::kCylinder) {
        rolls.emplace_back(0.0, 0.0);  // any direction across a cylinder: no wrist roll
      } else {
        for (const Eigen::Vector3d& c : closings) {
          const double roll = k.RollForClosingDirection(p, pitch, c);
          rolls.emplace_back(std::fabs(roll), roll);
        }
      }
      std::sort(rolls.begin(), rolls.end());
      for (const auto& [abs_roll, roll] : rolls) {
        const GripperPose grasp{p, pitch, roll};
        if (object.shape != ObjectShape::kCylinder) {
          // The pads (normal: gripper y) must face two of the box's faces.
          const Eigen::Vector3d y = k.PoseToFrame(grasp).linear().col(1);
          double along = 0;
          for (const Eigen::Vector3d& c : closings) along = std::max(along, std::fabs(y.dot(c)));
          if (along < std::cos(options.max_face_misalignment)) continue;
        }
        const Eigen::Vector3d axis = k.PoseToFrame(grasp).linear().col(2);
        candidates.push_back({GraspKind::kTopDown, grasp, {p - options.approach_distance * axis, pitch, roll}});
        // At the edge of the reach: come in horizontally from the robot's side instead.
        const Eigen::Vector3d in = Eigen::Vector3d(axis.x(), axis.y(), 0.0).normalized();
        candidates.push_back({GraspKind::kTopDown, grasp, {p - options.approach_distance * in, pitch, roll}});
      }
    }
  }
  // Side grasps (standing objects only).
  if (standing && options.allow_side) {
    const double z = table.height + std::clamp(o.length / 2, options.side_min_height, std::max(o.length - 0.015, 0.0));
    const Eigen::Vector3d p(o.center.x(), o.center.y(), z);
    const double azimuth = k.Azimuth(p);
    bool aligned = object.shape == ObjectShape::kCylinder;
    if (!aligned) {
      // A face normal must be across the arm plane (within the tolerance, modulo 90 deg).
      const double face = std::atan2(o.frame(1, 0), o.frame(0, 0));
      const double d = std::remainder(face - azimuth, kPi / 2);
      aligned = std::fabs(d) < options.side_box_alignment;
    }
    if (aligned) {
      const Eigen::Vector3d back(std::cos(azimuth), std::sin(azimuth), 0.0);
      candidates.push_back({GraspKind::kSide, {p, kPi / 2, 0.0}, {p - options.side_approach * back, kPi / 2, 0.0}});
    }
  }

  // The reason reported is that of the first (preferred) candidate.
  std::string first_reason;
  const auto note = [&](const std::string& reason) {
    if (first_reason.empty()) first_reason = reason;
  };
  for (const Candidate& c : candidates) {
    const IkResult pre = k.Solve(c.pre, current, GraspIk(options, false));
    if (pre.status != IkStatus::kOk) {
      note(std::string("pre-grasp ") + ToString(pre.status));
      continue;
    }
    const IkResult g = k.Solve(c.grasp, pre.best.q, GraspIk(options, false));
    if (g.status != IkStatus::kOk) {
      note(std::string("grasp ") + ToString(g.status));
      continue;
    }
    bool palm_hits = false;
    for (const Eigen::Vector3d& pt : PalmPoints(k, g.best.q)) {
      palm_hits = palm_hits || InsideObject(pt, o, object.shape == ObjectShape::kCylinder, options.base_size / 2,
                                             options.palm_clearance);
    }
    if (palm_hits) {
      note("the palm would touch the object");
      continue;
    }
    if (auto hit = planner.Collision(pre.best.q, world)) {
      note("pre-grasp hits the " + *hit);
      continue;
    }
    const MotionResult approach = planner.CartesianMove(pre.best.q, c.grasp, world);
    if (!approach.ok) {
      note("approach: " + approach.error);
      continue;
    }
    // Lift straight up; at the edge of the reach, clear the table first, then rise while
    // pulling the object towards the robot.
    const JointVector q_grasp = approach.trajectory.points.back();
    const IkOptions held_ik = GraspIk(options, true);
    GripperPose lift{c.grasp.position + Eigen::Vector3d(0, 0, options.lift_height), c.grasp.pitch, c.grasp.roll};
    MotionResult lifting = planner.CartesianMove(q_grasp, lift, world, held_ik);
    if (!lifting.ok) {
      const Eigen::Vector3d axis = k.PoseToFrame(c.grasp).linear().col(2);
      const Eigen::Vector3d in = -Eigen::Vector3d(axis.x(), axis.y(), 0.0).normalized();
      const GripperPose clear{c.grasp.position + Eigen::Vector3d(0, 0, options.lift_clear), c.grasp.pitch, c.grasp.roll};
      lift.position = c.grasp.position + Eigen::Vector3d(0, 0, options.lift_height) + options.lift_pull * in;
      MotionResult first = planner.CartesianMove(q_grasp, clear, world, held_ik);
      MotionResult second = first.ok ? planner.CartesianMove(first.trajectory.points.back(), lift, world, held_ik)
                                     : MotionResult{};
      if (!first.ok || !second.ok) {
        note("lift: " + lifting.error);
        continue;
      }
      lifting = first;
      lifting.trajectory.Append(second.trajectory);
    }
    plan.ok = true;
    plan.kind = c.kind;
    plan.pre_grasp = c.pre;
    plan.grasp = c.grasp;
    plan.lift = lift;
    plan.q_pre = pre.best.q;
    plan.q_grasp = q_grasp;
    plan.q_lift = lifting.trajectory.points.back();
    plan.approach = approach.trajectory;
    plan.lifting = lifting.trajectory;
    const Eigen::Isometry3d gf = k.GraspFrame(q_grasp);
    plan.held.center = gf.linear().transpose() * (o.center - gf.translation());
    plan.held.rotation = gf.linear().transpose() * o.frame;
    plan.held.half = Eigen::Vector3d(options.base_size / 2, options.base_size / 2, o.length / 2);
    plan.axis_in_gripper = gf.linear().transpose() * o.axis;
    plan.center_above_table = o.center.z() - table.height;
    return plan;
  }
  plan.reason = "no feasible grasp (" + (first_reason.empty() ? std::string("no candidate") : first_reason) + ")";
  return plan;
}

bool IsHeld(double gap, const GraspPlan& plan, const GraspOptions& options) {
  return std::fabs(gap - plan.width) <= options.held_tolerance && gap > options.closed_gap + 0.01;
}

namespace {

// Sets the held object's centre down at `target` (base frame) with the first of the
// gripper orientations (pitch, roll) whose above pose, lowering and retreat are feasible.
PlacePlan PlaceWithOrientations(const GraspPlan& grasp, const Eigen::Vector3d& target,
                                const std::vector<std::pair<double, double>>& orientations, const ArmWorld& world,
                                const ArmMotionPlanner& planner, const JointVector& current,
                                const GraspOptions& options, std::string last_reason) {
  PlacePlan plan;
  const ArmKinematics& k = planner.kinematics();
  // Holding the object, a half turn of the roll is no longer the same pose.
  const IkOptions held_ik = GraspIk(options, true);
  for (const auto& [pitch, roll] : orientations) {
    // The grasp centre p with p + R(p) c = target; R depends on p's azimuth: iterate.
    GripperPose place{target, pitch, roll};
    for (int it = 0; it < 8; ++it) {
      const Eigen::Isometry3d f = k.PoseToFrame(place);
      place.position = target - f.linear() * grasp.held.center;
    }
    // Lower along the gripper axis when it points down, else straight down.
    const Eigen::Vector3d axis = k.PoseToFrame(place).linear().col(2);
    const Eigen::Vector3d back = axis.z() < -0.5 ? Eigen::Vector3d(-axis) : Eigen::Vector3d::UnitZ();
    const GripperPose above{place.position + options.approach_distance * back, pitch, roll};
    const GripperPose retreat = above;
    const IkResult qa = k.Solve(above, current, held_ik);
    if (qa.status != IkStatus::kOk) {
      last_reason = std::string("above the spot: ") + ToString(qa.status);
      continue;
    }
    if (auto hit = planner.Collision(qa.best.q, world, grasp.held)) {
      last_reason = "above the spot the arm or object hits the " + *hit;
      continue;
    }
    const MotionResult lowering = planner.CartesianMove(qa.best.q, place, world, held_ik);
    if (!lowering.ok) {
      last_reason = "lowering: " + lowering.error;
      continue;
    }
    const JointVector q_place = lowering.trajectory.points.back();
    const MotionResult up = planner.CartesianMove(q_place, retreat, world, held_ik);
    if (!up.ok) {
      last_reason = "retreat: " + up.error;
      continue;
    }
    plan.ok = true;
    plan.above = above;
    plan.place = place;
    plan.retreat = retreat;
    plan.q_above = qa.best.q;
    plan.q_place = q_place;
    plan.q_retreat = up.trajectory.points.back();
    plan.lowering = lowering.trajectory;
    plan.retreating = up.trajectory;
    return plan;
  }
  plan.reason = "no feasible placement (" + last_reason + ")";
  return plan;
}

}  // namespace

PlacePlan PlanPlace(const GraspPlan& grasp, const Eigen::Vector2d& spot, const Eigen::Vector3d& base_pose,
                    const TableEstimate& table, const ArmMotionPlanner& planner, const JointVector& current,
                    const GraspOptions& options) {
  ArmWorld world = TableWorld(table, base_pose);
  // The object's centre at the spot, standing.
  const Eigen::Vector3d target =
      MapToBase(base_pose, {spot.x(), spot.y(), table.height + grasp.object_length / 2 + options.place_clearance});
  // Gripper orientations (pitch, roll) turning the object's axis a (grasp frame) upright:
  // Rz(roll) brings a into the x-z plane, then Ry(pitch) onto +-z.
  const Eigen::Vector3d& a = grasp.axis_in_gripper;
  std::vector<std::pair<double, double>> orientations;
  const double r0 = std::atan2(-a.y(), a.x());
  for (double roll : {r0, WrapAngle(r0 + kPi)}) {
    const double h = std::cos(roll) * a.x() - std::sin(roll) * a.y();
    for (double pitch : {std::atan2(-h, a.z()), std::atan2(h, -a.z())}) {
      if (pitch < kPi / 3 - 1e-9 && pitch > -kPi + 1e-9) continue;  // keep the gripper pointing down or out
      orientations.emplace_back(WrapAngle(pitch), roll);
    }
  }
  // Closest to the grasp orientation first (least wrist motion).
  std::sort(orientations.begin(), orientations.end(), [&](const auto& x, const auto& y) {
    return std::fabs(WrapAngle(x.first - grasp.grasp.pitch)) + 0.5 * std::fabs(WrapAngle(x.second - grasp.grasp.roll)) <
           std::fabs(WrapAngle(y.first - grasp.grasp.pitch)) + 0.5 * std::fabs(WrapAngle(y.second - grasp.grasp.roll));
  });
  return PlaceWithOrientations(grasp, target, orientations, world, planner, current, options,
                               "no orientation turns the object upright");
}

PlacePlan PlanStandUp(const GraspPlan& grasp, const Eigen::Vector2d& spot, const Eigen::Vector3d& base_pose,
                      const TableEstimate& table, const ArmMotionPlanner& planner, const JointVector& current,
                      const GraspOptions& options) {
  GraspOptions flipping = options;
  flipping.allow_flip = true;
  PlacePlan plan = PlanPlace(grasp, spot, base_pose, table, planner, current, flipping);
  if (plan.ok) return plan;
  // From a shallow grasp (115-120 deg) the pose above the spot is beyond the joint limits;
  // half as far above it, it may not be.
  flipping.approach_distance = options.approach_distance / 2;
  PlacePlan nearer = PlanPlace(grasp, spot, base_pose, table, planner, current, flipping);
  return nearer.ok ? nearer : plan;
}

PlacePlan PlanPlaceAsGrasped(const GraspPlan& grasp, const Eigen::Vector2d& spot, const Eigen::Vector3d& base_pose,
                             const TableEstimate& table, const ArmMotionPlanner& planner,
                             const JointVector& current, const GraspOptions& options) {
  ArmWorld world = TableWorld(table, base_pose);
  // The grasp's pitch and roll (relative to the arm plane, which only turns about z) keep
  // the object as it lay; its centre as high above the table as when it was picked.
  const double above_table = grasp.center_above_table + options.place_clearance;
  const Eigen::Vector3d target = MapToBase(base_pose, {spot.x(), spot.y(), table.height + above_table});
  return PlaceWithOrientations(grasp, target, {{grasp.grasp.pitch, grasp.grasp.roll}}, world, planner, current,
                               options, "no orientation");
}

void AddObjectBoxes(std::span<const ObjectEstimate> objects, const TableEstimate& table,
                    const Eigen::Vector3d& base_pose, double half_width, double margin, ArmWorld* world) {
  for (const ObjectEstimate& o : objects) {
    const bool lying = o.posture == ObjectPosture::kLying;
    const double h = o.height > 0 ? o.height : 2 * half_width;
    const double along = lying ? std::max(o.length / 2, half_width) : half_width;
    const Eigen::Vector3d c = MapToBase(base_pose, o.center);
    world->boxes.push_back({"other object",
                            {c.x(), c.y(), table.height + h / 2},
                            {along + margin, half_width + margin, h / 2 + margin},
                            o.yaw - base_pose.z()});
  }
}

bool GraspClearsWorld(const GraspPlan& grasp, const ArmWorld& world, const ArmMotionPlanner& planner) {
  if (planner.Collision(grasp.q_pre, world)) return false;
  for (const JointVector& q : grasp.approach.points) {
    if (planner.Collision(q, world)) return false;
  }
  ArmWorld lifting = world;
  lifting.tables.clear();
  for (const JointVector& q : grasp.lifting.points) {
    if (planner.Collision(q, lifting, grasp.held)) return false;
  }
  return true;
}

std::vector<ObjectChoice> RankObjects(std::span<const ObjectEstimate> objects, const TableEstimate& table,
                                      const ArmMotionPlanner& planner, const JointVector& current,
                                      double min_clearance, const GraspOptions& options, const DockOptions& dock) {
  std::vector<ObjectChoice> out;
  for (size_t i = 0; i < objects.size(); ++i) {
    ObjectChoice c;
    c.index = static_cast<int>(i);
    for (size_t j = 0; j < objects.size(); ++j) {
      if (j != i) c.clearance = std::min(c.clearance, perception::FootprintGap(objects[i], objects[j]));
    }
    c.bearing = DockBearing(table, objects[i], dock);
    c.dock = DockPose(table, c.bearing, planner.kinematics().geometry(), dock);
    c.plan = PlanGrasp(objects[i], c.dock, table, planner, current, options);
    if (c.plan.ok && c.clearance < min_clearance) {
      std::vector<ObjectEstimate> others;
      for (size_t j = 0; j < objects.size(); ++j) {
        if (j != i) others.push_back(objects[j]);
      }
      ArmWorld world = TableWorld(table, c.dock);
      AddObjectBoxes(others, table, c.dock, options.base_size / 2, options.neighbour_margin, &world);
      if (!GraspClearsWorld(c.plan, world, planner)) {
        c.plan.ok = false;
        c.plan.reason = "the arm would hit another object";
      }
    }
    c.graspable = c.plan.ok;
    if (!c.plan.ok) {
      c.reason = c.clearance < min_clearance ? "too close to a neighbour for the fingers" : c.plan.reason;
    }
    out.push_back(std::move(c));
  }
  std::stable_sort(out.begin(), out.end(), [](const ObjectChoice& a, const ObjectChoice& b) {
    if (a.graspable != b.graspable) return a.graspable;
    return a.clearance > b.clearance;
  });
  return out;
}

MotionResult PlanStow(const GraspPlan& grasp, const ArmMotionPlanner& planner, const JointVector& current,
                      const GraspOptions& options, const StowOptions& stow) {
  return PlanStow(grasp, planner, current, ArmWorld{}, options, stow);
}

namespace {

// The joint move from `current` to the lowest and nearest stow pose clear of `world`.
MotionResult StowMove(const GraspPlan& grasp, const ArmMotionPlanner& planner, const JointVector& current,
                      const ArmWorld& world, const IkOptions& held_ik, const StowOptions& stow) {
  const ArmKinematics& k = planner.kinematics();
  MotionResult last;
  last.error = "no stow pose clears the robot";
  for (double z = stow.min_height; z <= stow.max_height + 1e-9; z += stow.step) {
    for (double d = stow.min_reach; d <= stow.max_reach + 1e-9; d += stow.step) {
      const GripperPose pose{{k.geometry().j1[0] + d, 0.0, z}, grasp.grasp.pitch, grasp.grasp.roll};
      const IkResult ik = k.Solve(pose, current, held_ik);
      if (ik.status != IkStatus::kOk) continue;
      if (planner.Collision(ik.best.q, world, grasp.held)) continue;
      MotionResult move = planner.JointMove(current, ik.best.q, world, grasp.held);
      if (move.ok) return move;
      last = move;
    }
  }
  return last;
}

}  // namespace

MotionResult PlanStow(const GraspPlan& grasp, const ArmMotionPlanner& planner, const JointVector& current,
                      ArmWorld world, const GraspOptions& options, const StowOptions& stow) {
  world.robot = RobotBody();
  const IkOptions held_ik = GraspIk(options, true);
  MotionResult direct = StowMove(grasp, planner, current, world, held_ik, stow);
  if (direct.ok || (world.boxes.empty() && world.tables.empty())) return direct;
  // Up and in first, in a straight line, the held object clear all along.
  const ArmKinematics& k = planner.kinematics();
  const GripperPose start = k.Forward(current);
  Eigen::Vector2d inwards = Eigen::Vector2d(k.geometry().j1[0], 0.0) - start.position.head<2>();
  inwards = inwards.norm() > 1e-9 ? Eigen::Vector2d(inwards.normalized()) : Eigen::Vector2d(-1.0, 0.0);
  std::vector<std::pair<double, double>> vias;
  for (double rise : stow.via_rises) {
    for (double pull : stow.via_pulls) vias.push_back({rise, pull});
  }
  std::stable_sort(vias.begin(), vias.end(),
                   [](const auto& a, const auto& b) { return a.first + a.second < b.first + b.second; });
  for (const auto& [rise, pull] : vias) {
    GripperPose via = start;
    via.position.z() += rise;
    via.position.head<2>() += pull * inwards;
    MotionResult up = planner.CartesianMove(current, via, world, held_ik);
    if (!up.ok) continue;
    const bool held_clear = std::none_of(up.trajectory.points.begin(), up.trajectory.points.end(),
                                         [&](const JointVector& q) { return planner.Collision(q, world, grasp.held); });
    if (!held_clear) continue;
    const MotionResult rest = StowMove(grasp, planner, up.trajectory.points.back(), world, held_ik, stow);
    if (!rest.ok) continue;
    up.trajectory.Append(rest.trajectory);
    return up;
  }
  direct.error += "; nor through a pose up and in";
  return direct;
}

std::vector<Eigen::Vector2d> PlacementCandidates(const TableEstimate& table, const PlacementOptions& options) {
  std::vector<Eigen::Vector2d> out;
  for (double r = table.radius - options.rim_margin; r >= options.min_ring_radius - 1e-9; r -= options.ring_step) {
    const int n = std::max(1, static_cast<int>(std::floor(2 * kPi * r / options.spacing + 1e-9)));
    // Half a step of phase per ring so neighbouring rings do not line up radially.
    const double phase = (out.empty() ? 0.0 : 0.5) * 2 * kPi / n;
    for (int i = 0; i < n; ++i) {
      const double a = phase + 2 * kPi * i / n;
      out.push_back(table.center + r * Eigen::Vector2d(std::cos(a), std::sin(a)));
    }
  }
  // The centre, when the innermost ring leaves room for it.
  bool centre_free = true;
  for (const Eigen::Vector2d& p : out) centre_free = centre_free && (p - table.center).norm() >= options.spacing - 1e-9;
  if (centre_free) out.push_back(table.center);
  return out;
}

std::optional<Eigen::Vector2d> ChoosePlacementSpot(const TableEstimate& table, std::span<const Eigen::Vector2d> placed,
                                                   const Eigen::Vector2d& reference, const PlacementOptions& options) {
  std::optional<Eigen::Vector2d> best;
  double best_distance = 1e18;
  for (const Eigen::Vector2d& c : PlacementCandidates(table, options)) {
    bool free = true;
    for (const Eigen::Vector2d& p : placed) free = free && (c - p).norm() >= options.spacing - 1e-9;
    if (!free) continue;
    const double d = (c - reference).norm();
    if (d < best_distance) {
      best_distance = d;
      best = c;
    }
  }
  return best;
}

}  // namespace youbot::autonomy::manipulation
