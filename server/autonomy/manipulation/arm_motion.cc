#include "server/autonomy/manipulation/arm_motion.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

namespace youbot::autonomy::manipulation {
namespace {

// Distance from p to a yawed box (0 inside).
double BoxDistance(const Eigen::Vector3d& p, const ObstacleBox& box) {
  const double c = std::cos(box.yaw), s = std::sin(box.yaw);
  const Eigen::Vector3d d = p - box.center;
  const Eigen::Vector3d local(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
  const Eigen::Vector3d out = (local.cwiseAbs() - box.half).cwiseMax(0.0);
  return out.norm();
}

// Distance from p to a solid vertical cylinder standing on the floor (0 inside).
double TableDistance(const Eigen::Vector3d& p, const TableObstacle& table) {
  const double radial = std::max(0.0, (p.head<2>() - table.center).norm() - table.radius);
  const double above = std::max(0.0, p.z() - table.height);
  return std::hypot(radial, above);
}

void AddBoxPoints(const Eigen::Isometry3d& frame, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, bool arm,
                  std::vector<ArmMotionPlanner::Probe>* out) {
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d corner((i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(), (i & 4) ? hi.z() : lo.z());
    out->push_back({frame * corner, 0.0, arm});
  }
  out->push_back({frame * (0.5 * (lo + hi)), 0.0, arm});
}

JointTrajectory Timed(const JointVector& from, const JointVector& to, double duration, double dt) {
  JointTrajectory t;
  const int n = std::max(1, static_cast<int>(std::ceil(duration / dt - 1e-9)));
  for (int k = 0; k <= n; ++k) {
    const double a = SmoothStep(static_cast<double>(k) / n);
    JointVector q;
    for (int i = 0; i < 5; ++i) q[i] = from[i] + a * (to[i] - from[i]);
    t.times.push_back(k * duration / n);
    t.points.push_back(q);
  }
  return t;
}

}  // namespace

double SmoothStep(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * (3 - 2 * s);
}

std::vector<ObstacleBox> RobotBody() {
  return {
      {"base", {0.0, 0.0, 0.084}, {0.285, 0.18, 0.05}, 0.0},
      {"deck", {0.0, 0.0, 0.1355}, {0.24, 0.14, 0.002}, 0.0},
      {"arm mount plate", {0.155, 0.0, 0.139}, {0.075, 0.06, 0.005}, 0.0},
      {"lidar", {0.25, 0.0, 0.156}, {0.025, 0.025, 0.022}, 0.0},
      {"mast", {-0.2, 0.0, 0.207}, {0.012, 0.012, 0.073}, 0.0},
      {"casing", {-0.2, 0.0, 0.305}, {0.066, 0.066, 0.025}, 0.0},
  };
}

JointVector JointTrajectory::Sample(double t) const {
  if (points.empty()) return {};
  if (t <= times.front()) return points.front();
  if (t >= times.back()) return points.back();
  const auto it = std::upper_bound(times.begin(), times.end(), t);
  const size_t k = static_cast<size_t>(it - times.begin());
  const double span = times[k] - times[k - 1];
  const double a = span > 0 ? (t - times[k - 1]) / span : 1.0;
  JointVector q;
  for (int i = 0; i < 5; ++i) q[i] = points[k - 1][i] + a * (points[k][i] - points[k - 1][i]);
  return q;
}

void JointTrajectory::Append(const JointTrajectory& next) {
  if (next.empty()) return;
  if (empty()) {
    *this = next;
    return;
  }
  const double offset = duration();
  points.back() = next.points.front();
  for (size_t k = 1; k < next.points.size(); ++k) {
    times.push_back(offset + next.times[k]);
    points.push_back(next.points[k]);
  }
}

ArmMotionPlanner::ArmMotionPlanner(const ArmKinematics& kinematics, const MotionOptions& options)
    : kinematics_(kinematics), options_(options) {}

std::vector<ArmMotionPlanner::Probe> ArmMotionPlanner::Probes(const JointVector& q,
                                                              const std::optional<HeldObject>& held,
                                                              bool gripper_closed) const {
  const ArmFrames f = kinematics_.Frames(q);
  std::vector<Probe> out;
  const auto chain = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, double skip) {
    const double length = (b - a).norm();
    const int n = std::max(1, static_cast<int>(std::ceil((length - skip) / options_.sphere_step)));
    for (int k = 0; k <= n; ++k) {
      const double s = skip + (length - skip) * k / n;
      out.push_back({a + (b - a) * (s / std::max(length, 1e-12)), options_.link_radius, true});
    }
  };
  // Link 2 sits on the turret: its first 5 cm cannot reach anything the joint limits allow.
  chain(f.j2.translation(), f.j3.translation(), 0.05);
  chain(f.j3.translation(), f.j4.translation(), 0.0);
  chain(f.j4.translation(), f.j5.translation(), 0.0);
  // Palm and finger pads, fully open or closed (j5 frame).
  AddBoxPoints(f.j5, {-0.022, -0.058, 0.006}, {0.022, 0.058, 0.030}, false, &out);
  const double pads = gripper_closed ? 0.011 : 0.051;
  AddBoxPoints(f.j5, {-0.011, -pads, 0.035}, {0.011, pads, 0.080}, false, &out);
  if (held) {
    const Eigen::Isometry3d frame = f.grasp * Eigen::Translation3d(held->center) * Eigen::Isometry3d(held->rotation);
    const size_t first = out.size();
    AddBoxPoints(frame, -held->half, held->half, false, &out);
    for (size_t i = first; i < out.size(); ++i) out[i].held = true;
  }
  return out;
}

std::optional<std::string> ArmMotionPlanner::Collision(const JointVector& q, const ArmWorld& world,
                                                       const std::optional<HeldObject>& held) const {
  return CollisionWithin(q, world, held, options_.table_margin);
}

std::optional<std::string> ArmMotionPlanner::CollisionWithin(const JointVector& q, const ArmWorld& world,
                                                             const std::optional<HeldObject>& held,
                                                             double held_margin) const {
  for (const Probe& p : Probes(q, held, world.gripper_closed)) {
    const double margin = p.held ? std::max(held_margin, options_.table_margin) : options_.table_margin;
    if (p.point.z() - p.radius < world.floor_z + options_.floor_margin) return "floor";
    for (const ObstacleBox& b : world.robot) {
      if (BoxDistance(p.point, b) < p.radius + options_.robot_margin) return "robot " + b.name;
    }
    for (const ObstacleBox& b : world.boxes) {
      if (BoxDistance(p.point, b) < p.radius + margin) return b.name.empty() ? "box" : b.name;
    }
    for (const TableObstacle& t : world.tables) {
      if (TableDistance(p.point, t) < p.radius + margin) return "table";
    }
  }
  return std::nullopt;
}

MotionResult ArmMotionPlanner::Segment(const JointVector& from, const JointVector& to, const ArmWorld& world,
                                       const std::optional<HeldObject>& held) const {
  MotionResult r;
  double duration = options_.min_duration, largest = 0;
  for (int i = 0; i < 5; ++i) {
    duration = std::max(duration, std::fabs(to[i] - from[i]) / options_.joint_speed[i]);
    largest = std::max(largest, std::fabs(to[i] - from[i]));
  }
  const int checks = std::max(1, static_cast<int>(std::ceil(largest / options_.check_step)));
  for (int k = 0; k <= checks; ++k) {
    const double a = static_cast<double>(k) / checks;
    JointVector q;
    for (int i = 0; i < 5; ++i) q[i] = from[i] + a * (to[i] - from[i]);
    if (auto hit = CollisionWithin(q, world, held, options_.held_margin)) {
      r.error = "joint move hits the " + *hit;
      return r;
    }
  }
  r.ok = true;
  r.trajectory = Timed(from, to, duration, options_.dt);
  return r;
}

MotionResult ArmMotionPlanner::JointMove(const JointVector& from, const JointVector& to, const ArmWorld& world,
                                         const std::optional<HeldObject>& held) const {
  MotionResult r;
  if (!kinematics_.WithinLimits(to)) {
    r.error = "joint move target beyond the joint limits";
    return r;
  }
  MotionResult direct = Segment(from, to, world, held);
  if (direct.ok) return direct;
  // Through a retract pose: up with j1 fixed, turn j1, down to the target.
  std::vector<std::pair<JointVector, JointVector>> retracts;
  if (!held) {
    retracts.push_back({{from[0], options_.retract[1], options_.retract[2], options_.retract[3], from[4]},
                        {to[0], options_.retract[1], options_.retract[2], options_.retract[3], to[4]}});
  } else {
    for (double j2 : options_.held_retract_j2) {
      const auto up_from = HeldRetract(from, j2);
      const auto up_to = HeldRetract(to, j2);
      if (up_from && up_to) retracts.push_back({*up_from, *up_to});
    }
  }
  std::string error = retracts.empty() ? std::string("no retract pose within the joint limits") : std::string();
  for (const auto& [up_from, up_to] : retracts) {
    MotionResult a = Segment(from, up_from, world, held);
    MotionResult b = a.ok ? Segment(up_from, up_to, world, held) : MotionResult{};
    MotionResult c = b.ok ? Segment(up_to, to, world, held) : MotionResult{};
    if (!a.ok || !b.ok || !c.ok) {
      if (error.empty()) error = !a.ok ? a.error : !b.ok ? b.error : c.error;
      continue;
    }
    r.ok = true;
    r.trajectory = a.trajectory;
    r.trajectory.Append(b.trajectory);
    r.trajectory.Append(c.trajectory);
    return r;
  }
  r.error = direct.error + "; and through the retract pose: " + error;
  return r;
}

std::optional<JointVector> ArmMotionPlanner::HeldRetract(const JointVector& q, double j2) const {
  const ArmGeometry& g = kinematics_.geometry();
  const double m = options_.held_retract_margin;
  const double pitch = q[1] + q[2] + q[3];
  const double j4 = std::clamp(pitch - j2, g.lower[3] + m, g.upper[3] - m);
  const double j3 = pitch - j2 - j4;
  if (j3 < g.lower[2] + m || j3 > g.upper[2] - m || j2 < g.lower[1] + m || j2 > g.upper[1] - m) return std::nullopt;
  return JointVector{q[0], j2, j3, j4, q[4]};
}

MotionResult ArmMotionPlanner::CartesianMove(const JointVector& from, const GripperPose& to, const ArmWorld& world,
                                             const std::optional<IkOptions>& ik_override) const {
  MotionResult r;
  IkOptions ik_options = options_.ik;
  ik_options.roll_symmetric = ik_options.roll_symmetric || options_.symmetric_gripper;
  if (ik_override) ik_options = *ik_override;
  const GripperPose start = kinematics_.Forward(from);
  const double dpitch = WrapAngle(to.pitch - start.pitch);
  double droll = WrapAngle(to.roll - start.roll);
  // A symmetric gripper turns the shorter way to an equivalent roll.
  if (ik_options.roll_symmetric) droll = std::remainder(droll, std::numbers::pi);
  const double distance = (to.position - start.position).norm();
  double duration = std::max({options_.min_duration, distance / options_.linear_speed,
                              std::fabs(dpitch) / options_.angular_speed, std::fabs(droll) / options_.angular_speed});
  // Samples fine enough for the branch-jump test, then timed.
  const int n = std::max({1, static_cast<int>(std::ceil(duration / options_.dt - 1e-9)),
                          static_cast<int>(std::ceil(distance / 0.005))});
  std::vector<JointVector> points = {from};
  std::vector<double> fractions = {0.0};
  JointVector previous = from;
  for (int k = 1; k <= n; ++k) {
    const double u = static_cast<double>(k) / n;
    GripperPose p;
    p.position = start.position + u * (to.position - start.position);
    p.pitch = start.pitch + u * dpitch;
    p.roll = start.roll + u * droll;
    const IkResult ik = kinematics_.Solve(p, previous, ik_options);
    if (ik.status != IkStatus::kOk) {
      r.error = std::string("Cartesian move: a waypoint is ") + ToString(ik.status);
      return r;
    }
    JointVector q = ik.best.q;
    for (int i = 0; i < 5; ++i) {
      if (std::fabs(q[i] - previous[i]) > options_.max_joint_step) {
        r.error = "Cartesian move: the IK branch jumps at joint " + std::to_string(i + 1);
        return r;
      }
    }
    if (auto hit = Collision(q, world)) {
      r.error = "Cartesian move hits the " + *hit;
      return r;
    }
    points.push_back(q);
    fractions.push_back(u);
    previous = q;
  }
  // Joint speeds: stretch the move when a joint would exceed its limit (the smoothstep peak
  // is 1.5x the mean speed).
  for (size_t k = 1; k < points.size(); ++k) {
    const double du = fractions[k] - fractions[k - 1];
    for (int i = 0; i < 5; ++i) {
      const double mean_needed = std::fabs(points[k][i] - points[k - 1][i]) / du;  // rad per unit u
      duration = std::max(duration, mean_needed / options_.joint_speed[i]);
    }
  }
  // Re-time: waypoint k is at fraction u_k of the path; the timing law s(t) = smoothstep(t/T).
  const int m = std::max(1, static_cast<int>(std::ceil(duration / options_.dt - 1e-9)));
  JointTrajectory t;
  for (int k = 0; k <= m; ++k) {
    const double s = SmoothStep(static_cast<double>(k) / m);
    const auto it = std::lower_bound(fractions.begin(), fractions.end(), s);
    size_t j = std::clamp<size_t>(static_cast<size_t>(it - fractions.begin()), 1, points.size() - 1);
    const double a = (s - fractions[j - 1]) / (fractions[j] - fractions[j - 1]);
    JointVector q;
    for (int i = 0; i < 5; ++i) q[i] = points[j - 1][i] + a * (points[j][i] - points[j - 1][i]);
    t.times.push_back(k * duration / m);
    t.points.push_back(q);
  }
  r.ok = true;
  r.trajectory = std::move(t);
  return r;
}

}  // namespace youbot::autonomy::manipulation
