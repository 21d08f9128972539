#include "server/autonomy/autonomy.h"

#include <chrono>

#include "server/autonomy/localization/localizer.h"
#include "server/autonomy/mapping/mapper.h"

namespace youbot::autonomy {

struct Autonomy::Impl {
  explicit Impl(LocalizationMode mode) : mode(mode), localizer(mode) {}

  LocalizationMode mode;
  localization::Localizer localizer;
  mapping::Mapper mapper;
  BehaviorStatus status;
  bool exploring = false;
  double observe_ms = 0.0;
  double last_tick_ms = 0.0;
  double time = 0.0;
};

namespace {
using Clock = std::chrono::steady_clock;
double MillisecondsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}
}  // namespace

Autonomy::Autonomy(LocalizationMode mode) : impl_(std::make_unique<Impl>(mode)) {}
Autonomy::~Autonomy() = default;

void Autonomy::Observe(const SensorFrame& sensors) {
  const auto start = Clock::now();
  impl_->time = sensors.time;
  impl_->localizer.Update(sensors);
  const Eigen::Vector3d& pose = impl_->localizer.estimate().pose;
  impl_->mapper.ClearFootprint(pose);
  if (sensors.scan) impl_->mapper.Insert(*sensors.scan, pose);
  impl_->observe_ms = MillisecondsSince(start);
}

CommandFrame Autonomy::Act(const SensorFrame& sensors) {
  const auto start = Clock::now();
  CommandFrame command;
  impl_->last_tick_ms = impl_->observe_ms + MillisecondsSince(start);
  return command;
}

const PoseEstimate& Autonomy::pose() const { return impl_->localizer.estimate(); }

MapView Autonomy::map() const {
  MapView view;
  const auto& grid = impl_->mapper.grid();
  view.version = grid.version();
  view.stamp = impl_->time;
  view.resolution = grid.geometry().resolution;
  view.width = grid.geometry().width;
  view.height = grid.geometry().height;
  view.origin = grid.geometry().origin;
  view.cells = grid.ToOccupancy();
  return view;
}

uint64_t Autonomy::map_version() const { return impl_->mapper.grid().version(); }

void Autonomy::StartExplore(const ExploreOptions& options) {
  impl_->status = BehaviorStatus{};
  impl_->status.state = BehaviorState::kRunning;
  impl_->status.phase = "exploring";
  impl_->status.started = impl_->time;
}

void Autonomy::Cancel() {
  if (impl_->status.state == BehaviorState::kRunning) impl_->status.state = BehaviorState::kCanceled;
}

const BehaviorStatus& Autonomy::status() const { return impl_->status; }

double Autonomy::last_tick_ms() const { return impl_->last_tick_ms; }

}  // namespace youbot::autonomy
