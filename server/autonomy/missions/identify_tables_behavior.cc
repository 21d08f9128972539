#include "server/autonomy/missions/identify_tables_behavior.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "server/autonomy/missions/behavior_common.h"
#include "server/autonomy/planning/path_checker.h"

namespace youbot::autonomy::missions {
namespace {

constexpr double kPi = std::numbers::pi;

double WrapAngle(double a) { return std::atan2(std::sin(a), std::cos(a)); }

perception::GridMap ToGridMap(const mapping::Mapper& mapper) {
  const auto& g = mapper.grid().geometry();
  perception::GridMap map;
  map.resolution = g.resolution;
  map.width = g.width;
  map.height = g.height;
  map.origin = g.origin;
  map.cells = mapper.grid().ToOccupancy();
  return map;
}

TableKind ToKind(perception::TableKind k) {
  switch (k) {
    case perception::TableKind::kEmpty: return TableKind::kEmpty;
    case perception::TableKind::kEasy: return TableKind::kEasy;
    case perception::TableKind::kHard: return TableKind::kHard;
    default: return TableKind::kUnknown;
  }
}

ObjectShapeGuess ToShape(perception::ObjectShape s) {
  switch (s) {
    case perception::ObjectShape::kBox: return ObjectShapeGuess::kBox;
    case perception::ObjectShape::kCylinder: return ObjectShapeGuess::kCylinder;
    default: return ObjectShapeGuess::kUnknown;
  }
}

// True when the straight line from `from` to the table edge crosses no occupied cell.
bool ClearView(const perception::GridMap& map, const Eigen::Vector2d& from, const Eigen::Vector2d& center,
               double radius) {
  const Eigen::Vector2d d = center - from;
  const double length = d.norm() - radius - 0.05;
  if (length <= 0) return false;
  const Eigen::Vector2d u = d / d.norm();
  for (double s = 0.0; s <= length; s += 0.5 * map.resolution) {
    const Eigen::Vector2d cell = map.ToCell(from + s * u);
    const int col = static_cast<int>(std::lround(cell.x())), row = static_cast<int>(std::lround(cell.y()));
    if (col < 0 || row < 0 || col >= map.width || row >= map.height) return false;
    if (map.At(col, row) >= 50) return false;
  }
  return true;
}

}  // namespace

ObservedObjectReport ToObservedObject(const perception::ObjectEstimate& e, double base_size) {
  ObservedObjectReport o;
  o.center = e.center;
  const double b = base_size;
  o.size = e.posture == perception::ObjectPosture::kStanding ? Eigen::Vector3d(b, b, e.height)
                                                            : Eigen::Vector3d(b, b, e.length);
  o.shape = ToShape(e.shape);
  o.yaw = e.yaw;
  o.standing = e.posture == perception::ObjectPosture::kStanding;
  return o;
}

IdentifyTablesBehavior::IdentifyTablesBehavior(const IdentifyTablesOptions& options, double start_time)
    : options_(options), planner_(options.theta_star), follower_(options.follower) {
  status_.state = BehaviorState::kRunning;
  status_.phase = "detecting";
  status_.started = start_time;
}

void IdentifyTablesBehavior::Cancel() {
  if (status_.state == BehaviorState::kRunning) Finish(BehaviorState::kCanceled);
}

void IdentifyTablesBehavior::Finish(BehaviorState state, const std::string& error) {
  follower_.Clear();
  goal_.reset();
  phase_ = Phase::kDone;
  EndStatus(state, error, status_);
  ++plan_version_;
}

void IdentifyTablesBehavior::UpdateStatus() {
  if (status_.state != BehaviorState::kRunning) return;
  const double n = std::max<double>(1.0, static_cast<double>(candidates_.size()));
  status_.fraction = std::clamp(static_cast<double>(current_) / n, 0.0, 0.99);
  status_.frontier_count = static_cast<int>(tables_.size());
  const std::string which = "table candidate " + std::to_string(current_ + 1) + "/" +
                            std::to_string(candidates_.size());
  switch (phase_) {
    case Phase::kDetecting: status_.phase = "detecting"; break;
    case Phase::kPlanning: status_.phase = "planning to " + which; break;
    case Phase::kApproaching: status_.phase = "approaching " + which; break;
    case Phase::kBackingOff: status_.phase = "backing off from " + which; break;
    case Phase::kScanning: status_.phase = "scanning " + which; break;
    case Phase::kDone: break;
  }
}

void IdentifyTablesBehavior::Detect(const mapping::Mapper& mapper) {
  candidates_ = perception::DetectTableCandidates(ToGridMap(mapper), options_.detector);
  if (static_cast<int>(candidates_.size()) > options_.max_candidates) {
    candidates_.resize(static_cast<size_t>(options_.max_candidates));
  }
  current_ = 0;
  attempts_ = 0;
  tried_bearings_.clear();
  if (candidates_.empty()) {
    Finish(BehaviorState::kFailed,
           "no round table candidate on the map; explore the house first (Explore, or IdentifyTables with "
           "explore_first)");
    return;
  }
  phase_ = Phase::kPlanning;
}

double IdentifyTablesBehavior::PanTowards(const Eigen::Vector3d& pose, const Eigen::Vector2d& target) const {
  const Eigen::Vector2d d = target - pose.head<2>();
  const double c = std::cos(pose.z()), s = std::sin(pose.z());
  const Eigen::Vector2d base(c * d.x() + s * d.y(), -s * d.x() + c * d.y());
  const Eigen::Vector2d from_casing = base - Eigen::Vector2d(options_.casing_x, 0.0);
  return std::atan2(from_casing.y(), from_casing.x());
}

bool IdentifyTablesBehavior::PlanView(const IdentifyTickInput& input, const mapping::Mapper& mapper) {
  const perception::TableCandidate& cand = candidates_[current_];
  const double radius = cand.radius > 0 ? cand.radius : options_.detector.table_radius;
  const double distance = radius + options_.standoff;
  const auto& costmap = mapper.costmap();
  const auto& g = costmap.geometry();
  const perception::GridMap map = ToGridMap(mapper);
  const Eigen::Vector2d to_robot = input.pose.head<2>() - cand.center;
  const double first = preferred_bearing_ ? *preferred_bearing_ : std::atan2(to_robot.y(), to_robot.x());
  const int n = std::max(4, options_.bearings);
  for (int k = 0; k < n; ++k) {
    // 0, +1, -1, +2, -2, ... steps around the table from the robot's side.
    const int step = (k + 1) / 2 * (k % 2 == 1 ? 1 : -1);
    const double bearing = WrapAngle(first + step * 2 * kPi / n);
    if (std::any_of(tried_bearings_.begin(), tried_bearings_.end(),
                    [&](double b) { return std::abs(WrapAngle(b - bearing)) < 1e-3; })) {
      continue;
    }
    const Eigen::Vector2d view = cand.center + distance * Eigen::Vector2d(std::cos(bearing), std::sin(bearing));
    const auto cell = g.CellAt(view);
    if (!g.Contains(cell)) continue;
    const int index = g.Index(cell);
    if (!costmap.IsTraversable(index) || costmap.cost(index) >= costmap.circumscribed_cost()) continue;
    if (!ClearView(map, view, cand.center, radius)) continue;
    tried_bearings_.push_back(bearing);
    auto path = planner_.Plan(costmap, input.pose.head<2>(), view);
    if (!path) continue;
    follower_.SetPath(std::move(*path), cand.center);
    goal_ = view;
    view_bearing_ = bearing;
    best_remaining_ = 1e9;
    progress_time_ = input.time;
    ++plan_version_;
    return true;
  }
  return false;
}

void IdentifyTablesBehavior::NextCandidate() {
  if (pending_) Record(*pending_);  // the views taken so far, when no further view could be had
  pending_.reset();
  preferred_bearing_.reset();
  views_done_ = 0;
  ++current_;
  attempts_ = 0;
  tried_bearings_.clear();
  clouds_.clear();
  follower_.Clear();
  goal_.reset();
  ++plan_version_;
  const bool enough = static_cast<int>(tables_.size()) >= options_.expected_tables;
  if (current_ >= candidates_.size() || enough) {
    if (tables_.empty()) {
      Finish(BehaviorState::kFailed, "no table candidate could be confirmed with the depth sensor (" +
                                         std::to_string(candidates_.size()) +
                                         " candidates); explore the whole house first");
    } else {
      Finish(BehaviorState::kSucceeded);
    }
    return;
  }
  phase_ = Phase::kPlanning;
}

void IdentifyTablesBehavior::FinishScans() {
  const perception::TableCandidate& cand = candidates_[current_];
  const perception::MapCloud cloud = perception::StitchClouds(clouds_, options_.stitch);
  perception::TableAnalysis a = perception::AnalyzeTable(cloud, cand.center, options_.analysis);
  ++views_done_;
  if (!a.ok) {
    pending_.reset();  // no table top there: a false candidate
    NextCandidate();
    return;
  }
  const bool look_again = !a.objects.empty() && views_done_ < options_.views_with_objects;
  a.object_points.clear();
  pending_ = std::move(a);
  if (!look_again) {
    NextCandidate();
    return;
  }
  preferred_bearing_ = WrapAngle(view_bearing_ + options_.second_view_offset);
  attempts_ = 0;
  follower_.Clear();
  goal_.reset();
  ++plan_version_;
  phase_ = Phase::kPlanning;
}

void IdentifyTablesBehavior::Record(const perception::TableAnalysis& a) {
  for (const TableReport& t : tables_) {
    if ((t.center - a.table.circle.center).norm() < options_.detector.nms_distance) return;  // seen already
  }
  TableReport r;
  r.id = "table-" + std::to_string(tables_.size() + 1);
  r.center = a.table.circle.center;
  r.radius = a.table.circle.radius;
  r.height = a.table.top_height;
  r.kind = ToKind(a.classification.kind);
  r.confidence = a.classification.confidence;
  r.reason = a.classification.reason;
  for (const perception::ObjectEstimate& e : a.objects)
    r.objects.push_back(ToObservedObject(e, options_.analysis.object.base_size));
  tables_.push_back(std::move(r));
}

CommandFrame IdentifyTablesBehavior::Tick(const IdentifyTickInput& input, const mapping::Mapper& mapper,
                                          const control::SafetyLayer& safety) {
  CommandFrame command;
  if (status_.state != BehaviorState::kRunning) return command;
  if (!line_check_bound_) {
    line_check_bound_ = true;
    follower_.set_line_check(CostmapLineCheck(mapper.costmap(), options_.escape_radius));
  }
  if (phase_ == Phase::kDetecting) {
    Detect(mapper);
    UpdateStatus();
    return command;
  }
  if (phase_ == Phase::kPlanning) {
    if (attempts_ >= options_.max_attempts || !PlanView(input, mapper)) {
      NextCandidate();
      UpdateStatus();
      return command;
    }
    ++attempts_;
    phase_ = Phase::kApproaching;
  }
  if (phase_ == Phase::kApproaching) {
    const auto& costmap = mapper.costmap();
    const Eigen::Vector2d position = input.pose.head<2>();
    if (!planning::PathIsClear(costmap, follower_.path(), follower_.state().segment, position,
                               options_.escape_radius)) {
      phase_ = Phase::kPlanning;
      UpdateStatus();
      return command;
    }
    command.base = follower_.Compute(input.pose, input.previous, costmap.DistanceAt(position), input.dt);
    const double remaining = follower_.state().remaining;
    if (remaining < best_remaining_ - options_.stuck_progress) {
      best_remaining_ = remaining;
      progress_time_ = input.time;
    } else if (input.time - progress_time_ > options_.stuck_timeout) {
      follower_.Clear();
      backoff_direction_ = safety.AwayFromNearestPoint({-input.previous.forward, -input.previous.lateral});
      backoff_until_ = input.time + options_.backoff_time;
      phase_ = Phase::kBackingOff;
      command.base = {};
      ++plan_version_;
    }
    if (follower_.state().goal_reached) {
      follower_.Clear();
      command.base = {};
      phase_ = Phase::kScanning;
      scan_index_ = 0;
      scan_requested_ = false;
      phase_time_ = input.time;
      base_pan_ = PanTowards(input.pose, candidates_[current_].center);
      ++plan_version_;
    }
    UpdateStatus();
    return command;
  }
  if (phase_ == Phase::kBackingOff) {
    if (input.time < backoff_until_) {
      command.base = BackOffCommand(backoff_direction_, options_.backoff_speed, input.previous, input.dt,
                                    options_.follower.limits);
    } else {
      phase_ = Phase::kPlanning;  // another attempt, from where the base backed off to
    }
    UpdateStatus();
    return command;
  }
  if (phase_ == Phase::kScanning) {
    const int scans = 1 + static_cast<int>(options_.detail_pans.size());
    const bool wide = scan_index_ == 0;
    pan_target_ = base_pan_ + (wide ? 0.0 : options_.detail_pans[static_cast<size_t>(scan_index_ - 1)]);
    command.casing_pan = pan_target_;
    const SensorFrame* s = input.sensors;
    if (scan_requested_) {
      if (s && s->depth) {
        clouds_.push_back({*s->depth, input.pose});
        scan_requested_ = false;
        ++scan_index_;
        phase_time_ = input.time;
        if (scan_index_ >= scans) FinishScans();
      } else if (input.time - phase_time_ > options_.depth_timeout) {
        scan_requested_ = false;  // ask again
        phase_time_ = input.time;
      }
    } else {
      const bool settled = s && std::abs(WrapAngle(s->casing_pan - pan_target_)) < options_.pan_tolerance;
      const bool still = std::hypot(input.measured.forward, input.measured.lateral) < options_.settle_speed &&
                         std::abs(input.measured.yaw_rate) < 0.05;
      if ((settled && still) || input.time - phase_time_ > options_.pan_timeout) {
        command.depth_view_angle = wide ? options_.wide_view : options_.detail_view;
        scan_requested_ = true;
        phase_time_ = input.time;
      }
    }
  }
  UpdateStatus();
  return command;
}

}  // namespace youbot::autonomy::missions
