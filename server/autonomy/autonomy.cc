#include "server/autonomy/autonomy.h"

#include <chrono>
#include <cmath>
#include <stdexcept>

#include "server/autonomy/autonomy_options.h"
#include "server/autonomy/control/safety_layer.h"
#include "server/autonomy/localization/localizer.h"
#include "server/autonomy/localization/pose_2d.h"
#include "server/autonomy/localization/slam_localizer.h"
#include "server/autonomy/mapping/mapper.h"
#include "server/autonomy/missions/explore_behavior.h"
#include "server/autonomy/missions/identify_tables_behavior.h"
#include "server/autonomy/missions/transfer_objects_behavior.h"

namespace youbot::autonomy {

struct Autonomy::Impl {
  Impl(LocalizationMode mode, const AutonomyOptions& options)
      : options(options), localizer(mode, options.localization), mapper(options.mapping), safety(options.safety) {
    if (mode != LocalizationMode::kGpsAlways) slam = std::make_unique<localization::SlamLocalizer>(mode, options.slam);
  }

  // The pose every consumer uses: SLAM's when it runs, else the GPS localizer's.
  const PoseEstimate& estimate() const { return slam ? slam->estimate() : localizer.estimate(); }

  AutonomyOptions options;
  localization::Localizer localizer;
  std::unique_ptr<localization::SlamLocalizer> slam;  // modes without continuous GPS
  uint64_t map_version_offset = 0;  // keeps the version growing across re-rendered maps
  mapping::Mapper mapper;
  control::SafetyLayer safety;
  control::SafetyLayer docking_safety{options.transfer.docking_safety};  // next to a table
  std::unique_ptr<missions::ExploreBehavior> explore;
  std::unique_ptr<missions::IdentifyTablesBehavior> identify;
  missions::IdentifyTablesOptions identify_options;
  // The tables of the last identification as measured (from the poses of their scans),
  // the SLAM node each was measured beside, and `tables`: them moved with their nodes.
  std::vector<TableReport> measured_tables;
  std::vector<std::optional<localization::NodeAnchor>> table_anchors;
  std::vector<std::optional<localization::NodeAnchor>> identify_anchors;  // of the running one
  int followed_optimizations = -1;  // the optimisation `tables` were last moved after
  std::vector<TableReport> tables;
  std::unique_ptr<missions::TransferObjectsBehavior> transfer;
  std::vector<ObjectTransferReport> transfers;
  TransferProgress transfer_progress;
  bool explored = false;
  BehaviorStatus status;
  BaseVelocity previous;
  std::optional<Eigen::Vector2d> lidar_ahead;
  double observe_ms = 0.0;
  double last_tick_ms = 0.0;
  double time = 0.0;
  double last_act_time = -1.0;
  uint64_t plan_epoch = 0;
  uint64_t seen_plan_version = 0;
  std::vector<double> no_times;

  void FollowTableAnchors();
};

namespace {

using Clock = std::chrono::steady_clock;

double MillisecondsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

AutonomyOptions ParseOptions(const std::string& text) {
  if (text.empty()) return {};
  AutonomyOptions options;
  try {
    options = nlohmann::json::parse(text).get<AutonomyOptions>();
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(std::string("autonomy options: ") + e.what());
  }
  if (const std::string error = missions::ValidateExploreOptions(options.explore); !error.empty()) {
    throw std::invalid_argument("autonomy options: " + error);
  }
  return options;
}

// The end of the lidar ray that points straight ahead of the base, map frame.
std::optional<Eigen::Vector2d> StraightAhead(const LidarScan& scan, const Eigen::Vector3d& pose) {
  if (scan.ranges.empty() || scan.angle_increment <= 0.0) return std::nullopt;
  const long i = std::lround((-scan.mount.z() - scan.angle_min) / scan.angle_increment);
  if (i < 0 || i >= static_cast<long>(scan.ranges.size())) return std::nullopt;
  double r = scan.ranges[i];
  if (!std::isfinite(r) || r > scan.range_max) r = scan.range_max;
  const double a = scan.mount.z() + scan.angle_min + i * scan.angle_increment;
  const Eigen::Vector2d laser(scan.mount.x() + r * std::cos(a), scan.mount.y() + r * std::sin(a));
  return localization::TransformPoint(pose, laser);
}

// The tick input of the behaviours that drive the base, the arm and the sensors.
missions::IdentifyTickInput TickInput(const SensorFrame& sensors, const PoseEstimate& estimate,
                                      const BaseVelocity& previous, double dt) {
  missions::IdentifyTickInput input;
  input.time = sensors.time;
  input.pose = estimate.pose;
  input.measured = estimate.velocity;
  input.previous = previous;
  input.dt = dt;
  input.sensors = &sensors;
  return input;
}

// `table` moved by the rigid map-frame motion `motion` (x, y, yaw).
TableReport MovedTable(TableReport table, const Eigen::Vector3d& motion) {
  table.center = localization::TransformPoint(motion, table.center);
  for (ObservedObjectReport& o : table.objects) {
    o.center.head<2>() = localization::TransformPoint(motion, o.center.head<2>());
    o.yaw = localization::NormalizeAngle(o.yaw + motion.z());
  }
  return table;
}

}  // namespace

void Autonomy::Impl::FollowTableAnchors() {
  if (!slam || slam->num_optimizations() == followed_optimizations) return;
  followed_optimizations = slam->num_optimizations();
  for (size_t i = 0; i < measured_tables.size() && i < table_anchors.size() && i < tables.size(); ++i) {
    if (table_anchors[i]) tables[i] = MovedTable(measured_tables[i], slam->MotionSince(*table_anchors[i]));
  }
}

Autonomy::Autonomy(LocalizationMode mode) : impl_(std::make_unique<Impl>(mode, AutonomyOptions{})) {}
Autonomy::Autonomy(LocalizationMode mode, const std::string& options_json)
    : impl_(std::make_unique<Impl>(mode, ParseOptions(options_json))) {}
Autonomy::~Autonomy() = default;

void Autonomy::Observe(const SensorFrame& sensors) {
  const auto start = Clock::now();
  Impl& s = *impl_;
  s.time = sensors.time;
  s.localizer.Update(sensors);
  if (s.slam) {
    s.slam->Update(sensors, s.localizer.odometry().pose(), s.localizer.odometry().distance_travelled(),
                   s.localizer.map_in_world());
    const uint64_t before = s.mapper.grid().version();
    if (s.slam->StepRerender(&s.mapper) && s.mapper.grid().version() <= before) {
      s.map_version_offset += before + 1 - s.mapper.grid().version();
    }
    s.FollowTableAnchors();
  }
  const Eigen::Vector3d& pose = s.estimate().pose;
  s.mapper.ClearFootprint(pose);
  if (sensors.scan) {
    s.mapper.Insert(*sensors.scan, pose);
    // The safety layer remembers points in the odometry frame, which never jumps.
    s.safety.AddScan(*sensors.scan, s.localizer.odometry().pose(), sensors.time);
    if (s.transfer && s.transfer->status().state == BehaviorState::kRunning) {
      s.docking_safety.AddScan(*sensors.scan, s.localizer.odometry().pose(), sensors.time);
    }
    s.lidar_ahead = StraightAhead(*sensors.scan, pose);
  }
  s.observe_ms = MillisecondsSince(start);
}

CommandFrame Autonomy::Act(const SensorFrame& sensors) {
  const auto start = Clock::now();
  Impl& s = *impl_;
  CommandFrame command;
  const PoseEstimate& estimate = s.estimate();
  const double dt = s.last_act_time >= 0.0 && sensors.time > s.last_act_time
                        ? std::min(0.2, sensors.time - s.last_act_time)
                        : s.options.control_period;
  s.last_act_time = sensors.time;
  if (s.explore && s.explore->status().state == BehaviorState::kRunning) {
    missions::ExploreTickInput input;
    input.time = sensors.time;
    input.pose = estimate.pose;
    const double c = std::cos(estimate.pose.z());
    const double sn = std::sin(estimate.pose.z());
    input.velocity = {c * estimate.velocity.forward - sn * estimate.velocity.lateral,
                      sn * estimate.velocity.forward + c * estimate.velocity.lateral};
    input.lidar_ahead = s.lidar_ahead;
    input.previous = s.previous;
    input.dt = dt;
    command.base = s.explore->Tick(input, s.mapper, s.safety, s.localizer.odometry().distance_travelled());
    s.status = s.explore->status();
    command.base = s.safety.Limit(command.base, s.localizer.odometry().pose());
  }
  if (s.identify && s.identify->status().state == BehaviorState::kRunning) {
    command = s.identify->Tick(TickInput(sensors, estimate, s.previous, dt), s.mapper, s.safety);
    s.status = s.identify->status();
    while (s.identify_anchors.size() < s.identify->tables().size()) {
      s.identify_anchors.push_back(s.slam ? s.slam->NewestNode() : std::nullopt);
    }
    if (s.status.state == BehaviorState::kSucceeded) {
      s.measured_tables = s.tables = s.identify->tables();
      s.table_anchors = s.identify_anchors;
      s.followed_optimizations = -1;
      s.FollowTableAnchors();
    }
    command.base = s.safety.Limit(command.base, s.localizer.odometry().pose());
    if (s.identify->plan_version() != s.seen_plan_version) {
      s.seen_plan_version = s.identify->plan_version();
      ++s.plan_epoch;
    }
  }
  if (s.transfer && s.transfer->status().state == BehaviorState::kRunning) {
    command = s.transfer->Tick(TickInput(sensors, estimate, s.previous, dt), s.mapper);
    s.status = s.transfer->status();
    s.transfers = s.transfer->transfers();
    s.transfer_progress = s.transfer->progress();
    control::SafetyLayer& safety = s.transfer->docking() ? s.docking_safety : s.safety;
    command.base = safety.Limit(command.base, s.localizer.odometry().pose());
    if (s.transfer->plan_version() != s.seen_plan_version) {
      s.seen_plan_version = s.transfer->plan_version();
      ++s.plan_epoch;
    }
  }
  if (s.explore && s.explore->status().state == BehaviorState::kSucceeded) s.explored = true;
  if (!s.identify && !s.transfer && s.explore && s.explore->plan_version() != s.seen_plan_version) {
    s.seen_plan_version = s.explore->plan_version();
    ++s.plan_epoch;
  }
  s.previous = command.base;
  s.last_tick_ms = s.observe_ms + MillisecondsSince(start);
  return command;
}

const PoseEstimate& Autonomy::pose() const { return impl_->estimate(); }

MapView Autonomy::map() const {
  const Impl& s = *impl_;
  MapView view;
  const auto& grid = s.mapper.grid();
  view.version = map_version();
  view.stamp = s.time;
  view.resolution = grid.geometry().resolution;
  view.width = grid.geometry().width;
  view.height = grid.geometry().height;
  view.origin = grid.geometry().origin;
  view.cells = grid.ToOccupancy();
  if (s.transfer) {
    view.path = s.transfer->path();
    if (s.transfer->goal()) {
      view.has_goal = true;
      view.goal = *s.transfer->goal();
    }
  } else if (s.identify) {
    view.path = s.identify->path();
    if (s.identify->goal()) {
      view.has_goal = true;
      view.goal = *s.identify->goal();
    }
  } else if (s.explore) {
    view.path = s.explore->path();
    for (const auto& f : s.explore->frontiers()) view.frontiers.emplace_back(f.centroid, f.size());
    if (s.explore->goal()) {
      view.has_goal = true;
      view.goal = *s.explore->goal();
    }
  }
  return view;
}

uint64_t Autonomy::map_version() const {
  return impl_->mapper.grid().version() + impl_->plan_epoch + impl_->map_version_offset;
}

bool Autonomy::last_tick_optimized() const { return impl_->slam && impl_->slam->last_tick().optimized; }

std::vector<std::pair<double, Eigen::Vector3d>> Autonomy::trajectory() const {
  if (!impl_->slam) return {};
  return impl_->slam->Trajectory();
}

void Autonomy::StartExplore(const ExploreOptions& options) {
  Impl& s = *impl_;
  if (s.explore) s.explore->Cancel();
  if (s.identify) s.identify->Cancel();
  if (s.transfer) s.transfer->Cancel();
  s.identify.reset();
  s.transfer.reset();
  s.explore = std::make_unique<missions::ExploreBehavior>(s.options.explore, options, s.time,
                                                          s.localizer.odometry().distance_travelled());
  s.seen_plan_version = s.explore->plan_version();
  ++s.plan_epoch;
  s.status = s.explore->status();
}

void Autonomy::StartIdentifyTables() {
  Impl& s = *impl_;
  if (s.explore && s.explore->status().state == BehaviorState::kSucceeded) s.explored = true;
  if (s.explore) s.explore->Cancel();
  if (s.identify) s.identify->Cancel();
  if (s.transfer) s.transfer->Cancel();
  s.transfer.reset();
  s.identify = std::make_unique<missions::IdentifyTablesBehavior>(s.identify_options, s.time);
  s.identify_anchors.clear();
  s.seen_plan_version = s.identify->plan_version();
  ++s.plan_epoch;
  s.status = s.identify->status();
}

const std::vector<TableReport>& Autonomy::tables() const { return impl_->tables; }

void Autonomy::StartTransferObjects(const TransferRequest& request) {
  Impl& s = *impl_;
  if (s.explore && s.explore->status().state == BehaviorState::kSucceeded) s.explored = true;
  if (s.explore) s.explore->Cancel();
  if (s.identify) s.identify->Cancel();
  if (s.transfer) s.transfer->Cancel();
  s.transfer = std::make_unique<missions::TransferObjectsBehavior>(s.options.transfer, s.tables, request, s.time);
  s.transfers = s.transfer->transfers();
  s.transfer_progress = s.transfer->progress();
  s.seen_plan_version = s.transfer->plan_version();
  ++s.plan_epoch;
  s.status = s.transfer->status();
}

const std::vector<ObjectTransferReport>& Autonomy::transfers() const { return impl_->transfers; }

TransferProgress Autonomy::transfer_progress() const { return impl_->transfer_progress; }

bool Autonomy::explored() const {
  const Impl& s = *impl_;
  return s.explored || (s.explore && s.explore->status().state == BehaviorState::kSucceeded);
}

void Autonomy::Cancel() {
  Impl& s = *impl_;
  if (s.identify) {
    s.identify->Cancel();
    s.status = s.identify->status();
  }
  if (s.explore) {
    s.explore->Cancel();
    s.status = s.explore->status();
  }
  if (s.transfer) {
    // The arm is made safe first (see TransferObjectsBehavior::Cancel): the status may stay
    // kRunning in phase "stowing (canceling)" for a few more Act() calls.
    s.transfer->Cancel();
    s.status = s.transfer->status();
  }
  s.previous = BaseVelocity{};
}

const BehaviorStatus& Autonomy::status() const { return impl_->status; }

double Autonomy::last_tick_ms() const { return impl_->last_tick_ms; }

const std::vector<double>& Autonomy::planning_times_ms() const {
  return impl_->explore ? impl_->explore->planning_ms() : impl_->no_times;
}

std::optional<Eigen::Vector3d> Autonomy::map_in_world() const { return impl_->localizer.map_in_world(); }

}  // namespace youbot::autonomy
