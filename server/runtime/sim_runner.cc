#include "server/runtime/sim_runner.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <future>

#include "server/missions/identify_tables_mission.h"
#include "server/runtime/proto_convert.h"

namespace youbot::server {
namespace {
constexpr int kStepsPerTick =
    static_cast<int>(sim::World::kControlPeriod / sim::World::kPhysicsStep + 0.5);
constexpr size_t kTickRing = 1000;
using Ms = std::chrono::duration<double, std::milli>;
using Sec = std::chrono::duration<double>;

double Seconds(std::chrono::steady_clock::duration d) { return Sec(d).count(); }

void ApplyNoise(const v1::NoiseConfig& in, sim::Noise* noise) {
  if (in.has_lidar_range_stddev()) noise->lidar_range_stddev = in.lidar_range_stddev();
  if (in.has_wheel_slip()) noise->wheel_slip = in.wheel_slip();
  if (in.has_depth_stddev()) noise->depth_stddev = in.depth_stddev();
  if (in.has_seed()) noise->seed = in.seed();
}
}  // namespace

SimRunner::SimRunner(Hub& hub, MissionRunner& missions, SimRunnerOptions options)
    : hub_(hub), missions_(missions), options_(std::move(options)) {
  speed_ = options_.speed;
  base_scenario_ = options_.scenario;
  tick_ms_ring_.reserve(kTickRing);
}

SimRunner::~SimRunner() { Stop(); }

grpc::Status SimRunner::Start() {
  if (running_.load()) return grpc::Status::OK;
  stop_ = false;
  running_ = true;
  thread_ = std::thread([this] { Loop(); });
  ResetSpec spec;
  spec.scenario = options_.scenario;
  grpc::Status st = Call([this, spec]() mutable { return DoReset(std::move(spec)); },
                         options_.reset_timeout);
  if (!st.ok()) Stop();
  return st;
}

void SimRunner::Stop() {
  if (!thread_.joinable()) return;
  {
    std::lock_guard lock(mb_mu_);
    stop_ = true;
  }
  mb_cv_.notify_all();
  thread_.join();
  running_ = false;
}

bool SimRunner::Post(std::function<void()> fn) {
  {
    std::lock_guard lock(mb_mu_);
    if (stop_ || !running_) return false;
    mailbox_.push_back(std::move(fn));
  }
  mb_cv_.notify_all();
  return true;
}

grpc::Status SimRunner::Call(std::function<grpc::Status()> fn, std::chrono::milliseconds timeout) {
  auto promise = std::make_shared<std::promise<grpc::Status>>();
  auto future = promise->get_future();
  if (!Post([promise, fn = std::move(fn)] {
        try {
          promise->set_value(fn());
        } catch (const std::exception& e) {
          promise->set_value({grpc::StatusCode::INTERNAL, std::string("sim error: ") + e.what()});
        }
      }))
    return {grpc::StatusCode::UNAVAILABLE, "the simulation is not running (server shutting down)"};
  if (future.wait_for(timeout) != std::future_status::ready)
    return {grpc::StatusCode::UNAVAILABLE, "the simulation thread did not answer in time; retry"};
  try {
    return future.get();
  } catch (const std::future_error&) {
    return {grpc::StatusCode::UNAVAILABLE, "the simulation stopped before answering"};
  }
}

Ack SimRunner::CallAck(std::function<grpc::Status()> fn) {
  auto sim_time = std::make_shared<double>(0.0);
  Ack ack;
  ack.status = Call(
      [this, fn = std::move(fn), sim_time] {
        grpc::Status st = fn();
        *sim_time = SimTime();
        return st;
      },
      options_.command_timeout);
  ack.sim_time = *sim_time;
  if (ack.status.ok()) ack.message = "ok";
  return ack;
}

void SimRunner::DrainMailbox() {
  std::deque<std::function<void()>> work;
  {
    std::lock_guard lock(mb_mu_);
    work.swap(mailbox_);
  }
  for (auto& fn : work) fn();
}

double SimRunner::SimTime() const { return world_ ? world_->time() : 0.0; }

void SimRunner::Reanchor() {
  anchor_wall_ = WallClock::now();
  anchor_sim_ = SimTime();
  rtf_samples_.clear();
}

void SimRunner::Loop() {
  while (true) {
    DrainMailbox();
    {
      std::lock_guard lock(mb_mu_);
      if (stop_) break;
    }
    const auto now = WallClock::now();
    CheckDeadman(now);
    const bool can_step = world_ && !paused_ && !world_->diverged();
    if (!can_step) {
      if (world_ && world_->diverged() && !divergence_handled_) OnDivergence();
      std::unique_lock lock(mb_mu_);
      mb_cv_.wait_for(lock, std::chrono::milliseconds(20),
                      [&] { return stop_ || !mailbox_.empty(); });
      continue;
    }
    if (speed_ > 0.0) {
      const auto target = anchor_wall_ + std::chrono::duration_cast<WallClock::duration>(
                                             Sec((SimTime() - anchor_sim_) / speed_));
      if (now < target) {
        std::unique_lock lock(mb_mu_);
        mb_cv_.wait_until(lock, target, [&] { return stop_ || !mailbox_.empty(); });
        continue;
      }
      if (now - target > std::chrono::milliseconds(250)) {  // far behind: do not burst
        anchor_wall_ = now;
        anchor_sim_ = SimTime();
      }
    }
    if (steps_ % kStepsPerTick == 0) ControlTick();
    world_->Step();
    ++steps_;
    if (world_->diverged()) {
      OnDivergence();
      continue;
    }
    if (now - last_pose_pub_ >= std::chrono::duration_cast<WallClock::duration>(
                                    Sec(options_.pose_period)))
      PublishPoses();
  }
  // Shutting down: leave the robot still.
  if (world_) StopBase();
  std::lock_guard lock(mb_mu_);
  mailbox_.clear();  // waiters see a broken promise -> UNAVAILABLE
}

void SimRunner::ControlTick() {
  autonomy::SensorFrame sensors = world_->ReadSensors();
  estimate_truth_ = world_->TrueRobotPose();
  if (sensors.scan) last_scan_ = *sensors.scan;
  const auto t0 = WallClock::now();
  autonomy_->Observe(sensors);
  MissionContext ctx{*autonomy_, sensors, world_->time(), [this] { PublishMap(); }};
  std::optional<autonomy::CommandFrame> mission_cmd = missions_.Tick(ctx);
  const auto t1 = WallClock::now();
  last_tick_ms_ = Ms(t1 - t0).count();
  if (tick_ms_ring_.size() < kTickRing) {
    tick_ms_ring_.push_back(static_cast<float>(last_tick_ms_));
  } else {
    tick_ms_ring_[tick_ms_next_] = static_cast<float>(last_tick_ms_);
    tick_ms_next_ = (tick_ms_next_ + 1) % kTickRing;
  }

  autonomy::CommandFrame cmd;
  if (mission_cmd) {
    cmd = *mission_cmd;
    manual_active_ = false;
  } else {
    cmd.base = manual_active_ ? manual_ : autonomy::BaseVelocity{};
  }
  if (estop_) cmd.base = {};
  ApplyCommand(cmd);

  // Real-time factor over the last second of wall time.
  rtf_samples_.emplace_back(t1, world_->time());
  while (rtf_samples_.size() > 2 && t1 - rtf_samples_[1].first > std::chrono::seconds(1))
    rtf_samples_.pop_front();
  const double wall = Seconds(t1 - rtf_samples_.front().first);
  if (wall > 0.05) rtf_ = (world_->time() - rtf_samples_.front().second) / wall;

  last_sensors_ = std::move(sensors);
  have_sensors_ = true;
  PublishState(&last_sensors_);
  PublishStatus();
  PublishMap();
}

void SimRunner::ApplyCommand(const autonomy::CommandFrame& command) {
  world_->Apply(command);
  commanded_ = command.base;
  if (command.arm_targets) arm_targets_ = command.arm_targets;
  if (command.gripper_closed) gripper_closed_ = *command.gripper_closed;
  if (command.casing_pan) casing_pan_target_ = *command.casing_pan;
}

void SimRunner::StopBase() {
  manual_active_ = false;
  manual_ = {};
  autonomy::CommandFrame stop;
  ApplyCommand(stop);
}

void SimRunner::CheckDeadman(WallClock::time_point now) {
  if (!manual_active_ || !world_) return;
  if (Seconds(now - last_manual_) < options_.deadman_timeout) return;
  StopBase();
  Event("deadman", "no SetBaseVelocity for " + std::to_string(options_.deadman_timeout) +
                       " s of wall time: base stopped");
  PublishState(have_sensors_ ? &last_sensors_ : nullptr);
}

void SimRunner::OnDivergence() {
  divergence_handled_ = true;
  const std::string reason = world_->divergence_reason();
  missions_.EndActive(v1::FAILED, "physics diverged (" + reason + "); call Reset to rebuild the world",
                      autonomy_.get(), SimTime());
  manual_active_ = false;
  Event("error", "physics diverged: " + reason);
  PublishStatus();
}

grpc::Status SimRunner::MotionAllowed(const char* what) const {
  if (!world_) return {grpc::StatusCode::UNAVAILABLE, "no world yet"};
  if (estop_)
    return {grpc::StatusCode::FAILED_PRECONDITION,
            std::string("emergency stop is latched (") + estop_reason_ +
                "); call ReleaseEmergencyStop before " + what};
  if (world_->diverged())
    return {grpc::StatusCode::FAILED_PRECONDITION,
            "physics diverged (" + world_->divergence_reason() + "); call Reset first"};
  if (missions_.has_active())
    return {grpc::StatusCode::FAILED_PRECONDITION,
            "mission " + missions_.active_id() + " is driving the robot; CancelMission before " +
                what};
  return grpc::Status::OK;
}

Ack SimRunner::SetBaseVelocity(const autonomy::BaseVelocity& velocity) {
  return CallAck([this, velocity] {
    if (auto st = MotionAllowed("manual driving"); !st.ok()) return st;
    manual_ = velocity;
    manual_active_ = true;
    last_manual_ = WallClock::now();
    autonomy::CommandFrame cmd;
    cmd.base = velocity;
    ApplyCommand(cmd);
    return grpc::Status::OK;
  });
}

Ack SimRunner::SetArmJoints(const std::array<double, 5>& positions) {
  return CallAck([this, positions] {
    if (auto st = MotionAllowed("moving the arm"); !st.ok()) return st;
    autonomy::CommandFrame cmd;
    cmd.base = commanded_;
    cmd.arm_targets = positions;
    ApplyCommand(cmd);
    return grpc::Status::OK;
  });
}

Ack SimRunner::SetGripper(bool open) {
  return CallAck([this, open] {
    if (auto st = MotionAllowed("moving the gripper"); !st.ok()) return st;
    autonomy::CommandFrame cmd;
    cmd.base = commanded_;
    cmd.gripper_closed = !open;
    ApplyCommand(cmd);
    return grpc::Status::OK;
  });
}

Ack SimRunner::SetCasingPan(double pan) {
  return CallAck([this, pan] {
    if (auto st = MotionAllowed("turning the casing"); !st.ok()) return st;
    autonomy::CommandFrame cmd;
    cmd.base = commanded_;
    cmd.casing_pan = pan;
    ApplyCommand(cmd);
    return grpc::Status::OK;
  });
}

Ack SimRunner::EmergencyStop(const std::string& reason) {
  return CallAck([this, reason] {
    estop_ = true;
    estop_reason_ = reason.empty() ? "emergency stop" : reason;
    if (world_) StopBase();
    missions_.EndActive(v1::CANCELED, "emergency stop: " + estop_reason_, autonomy_.get(),
                        SimTime());
    Event("estop", estop_reason_);
    PublishState(have_sensors_ ? &last_sensors_ : nullptr);
    PublishStatus();
    return grpc::Status::OK;
  });
}

Ack SimRunner::ReleaseEmergencyStop() {
  return CallAck([this] {
    if (estop_) Event("estop_released", "emergency stop released");
    estop_ = false;
    estop_reason_.clear();
    PublishState(have_sensors_ ? &last_sensors_ : nullptr);
    PublishStatus();
    return grpc::Status::OK;
  });
}

grpc::Status SimRunner::Reset(ResetSpec spec, v1::SimulationStatus* out) {
  auto status = std::make_shared<v1::SimulationStatus>();
  grpc::Status st = Call(
      [this, spec = std::move(spec), status]() mutable {
        grpc::Status s = DoReset(std::move(spec));
        *status = BuildStatus();
        return s;
      },
      options_.reset_timeout);
  if (st.ok() && out) *out = *status;
  return st;
}

grpc::Status SimRunner::DoReset(ResetSpec spec) {
  if (missions_.has_active() && !spec.cancel_mission)
    return {grpc::StatusCode::FAILED_PRECONDITION,
            "mission " + missions_.active_id() +
                " is running; CancelMission first or set cancel_mission in the ResetRequest"};
  sim::Scenario base = spec.scenario ? std::move(*spec.scenario) : base_scenario_;
  sim::Scenario scenario = base;
  if (spec.mode) scenario.localization = *spec.mode;
  ApplyNoise(spec.noise, &scenario.noise);

  std::string error;
  std::unique_ptr<sim::World> world;
  try {
    world = sim::World::Create(scenario, &error);
  } catch (const std::exception& e) {
    error = e.what();
  }
  if (!world)
    return {grpc::StatusCode::INVALID_ARGUMENT,
            "the scenario cannot be built: " + (error.empty() ? "unknown error" : error)};
  auto autonomy = std::make_unique<autonomy::Autonomy>(ToAutonomy(scenario.localization));

  missions_.EndActive(v1::CANCELED, "canceled by Reset", autonomy_.get(), SimTime());
  world_ = std::move(world);
  autonomy_ = std::move(autonomy);
  base_scenario_ = std::move(base);
  scenario_ = std::move(scenario);
  occupancy_truth_.reset();
  ++reset_count_;
  steps_ = 0;
  manual_active_ = false;
  manual_ = {};
  commanded_ = {};
  arm_targets_.reset();
  gripper_closed_ = false;
  casing_pan_target_ = 0.0;
  last_scan_.reset();
  have_sensors_ = false;
  estimate_truth_ = world_->TrueRobotPose();
  divergence_handled_ = false;
  tick_ms_ring_.clear();
  tick_ms_next_ = 0;
  tick_p99_ms_ = 0.0;
  last_tick_ms_ = 0.0;
  rtf_ = 0.0;
  published_map_version_ = 0;
  published_tables_.clear();
  tables_epoch_ = 0;
  Reanchor();
  if (estop_) StopBase();

  auto scene = std::make_shared<v1::SceneModel>();
  ToProto(world_->Scene(), reset_count_, scene.get());
  hub_.scene.Publish(std::move(scene));
  hub_.map.Publish(nullptr);
  PublishPoses();
  PublishState(nullptr);
  PublishStatus();
  Event("reset", "world built from scenario '" + scenario_.name + "' (reset " +
                     std::to_string(reset_count_) + ")");
  return grpc::Status::OK;
}

grpc::Status SimRunner::ChangeStatus(std::function<void()> change, v1::SimulationStatus* out) {
  auto status = std::make_shared<v1::SimulationStatus>();
  grpc::Status st = Call(
      [this, change = std::move(change), status] {
        change();
        PublishStatus();
        *status = BuildStatus();
        return grpc::Status::OK;
      },
      options_.command_timeout);
  if (st.ok() && out) *out = *status;
  return st;
}

grpc::Status SimRunner::SetSpeed(double speed, v1::SimulationStatus* out) {
  return ChangeStatus(
      [this, speed] {
        speed_ = speed;
        Reanchor();
      },
      out);
}

grpc::Status SimRunner::Pause(v1::SimulationStatus* out) {
  return ChangeStatus(
      [this] {
        paused_ = true;
        rtf_ = 0.0;
      },
      out);
}

grpc::Status SimRunner::Resume(v1::SimulationStatus* out) {
  return ChangeStatus(
      [this] {
        paused_ = false;
        Reanchor();
      },
      out);
}

grpc::Status SimRunner::GroundTruth(v1::GroundTruth* out) {
  auto truth = std::make_shared<v1::GroundTruth>();
  grpc::Status st = Call(
      [this, truth] {
        if (!world_) return grpc::Status(grpc::StatusCode::UNAVAILABLE, "no world yet");
        const std::optional<Eigen::Vector3d> map_in_world = autonomy_->map_in_world();
        ToProto(world_->Truth(), estimate_truth_, scenario_, autonomy_->pose(), map_in_world, truth.get());
        if (!occupancy_truth_) occupancy_truth_ = sim::ComputeOccupancyTruth(scenario_);
        const uint64_t version = autonomy_->map_version();
        sim::CoverageScore score;
        score.reachable_free_area = occupancy_truth_->reachable_free_area();
        if (version > 0) {
          const autonomy::MapView map = autonomy_->map();
          sim::MapRaster raster;
          raster.resolution = map.resolution;
          raster.width = map.width;
          raster.height = map.height;
          raster.origin = map.origin;
          raster.cells = map.cells.data();
          raster.cell_count = map.cells.size();
          raster.map_in_world = map_in_world.value_or(scenario_.robot_start);
          score = sim::ScoreCoverage(*occupancy_truth_, raster);
        }
        truth->set_reachable_free_area(score.reachable_free_area);
        truth->set_mapped_free_area(score.mapped_free_area);
        truth->set_coverage(score.coverage);
        truth->set_free_coverage(score.free_coverage);
        truth->set_map_version(version);
        return grpc::Status::OK;
      },
      options_.command_timeout);
  if (st.ok() && out) *out = *truth;
  return st;
}

grpc::Status SimRunner::RequireExploredMap() {
  return Call(
      [this] {
        if (!autonomy_) return grpc::Status(grpc::StatusCode::UNAVAILABLE, "no world yet");
        if (autonomy_->explored()) return grpc::Status::OK;
        return grpc::Status(grpc::StatusCode::FAILED_PRECONDITION,
                            "no explored map: run Explore to the end first, or set explore_first "
                            "in the IdentifyTablesRequest");
      },
      options_.command_timeout);
}

grpc::Status SimRunner::RequireIdentifiedTables(std::vector<autonomy::TableReport>* tables) {
  auto copy = std::make_shared<std::vector<autonomy::TableReport>>();
  grpc::Status st = Call(
      [this, copy] {
        if (!autonomy_) return grpc::Status(grpc::StatusCode::UNAVAILABLE, "no world yet");
        if (autonomy_->tables().empty())
          return grpc::Status(grpc::StatusCode::FAILED_PRECONDITION,
                              "no tables identified: run IdentifyTables first, or set full_chain "
                              "in the TransferObjectsRequest");
        *copy = autonomy_->tables();
        return grpc::Status::OK;
      },
      options_.command_timeout);
  if (st.ok() && tables) *tables = std::move(*copy);
  return st;
}

grpc::Status SimRunner::StartMission(v1::MissionKind kind, const std::string& request_id,
                                     TaskFactory factory, v1::Mission* out) {
  auto mission = std::make_shared<v1::Mission>();
  grpc::Status st = Call(
      [this, kind, request_id, factory = std::move(factory), mission] {
        if (!world_) return grpc::Status(grpc::StatusCode::UNAVAILABLE, "no world yet");
        if (estop_)
          return grpc::Status(grpc::StatusCode::FAILED_PRECONDITION,
                              "emergency stop is latched (" + estop_reason_ +
                                  "); call ReleaseEmergencyStop before starting a mission");
        if (world_->diverged())
          return grpc::Status(grpc::StatusCode::FAILED_PRECONDITION,
                              "physics diverged; call Reset before starting a mission");
        grpc::Status s = missions_.Create(kind, request_id, factory(), SimTime(), mission.get());
        if (s.ok() && mission->state() == v1::QUEUED) {
          manual_active_ = false;
          Event("mission", mission->id() + " " + v1::MissionKind_Name(kind) + " queued");
        }
        return s;
      },
      options_.command_timeout);
  if (st.ok() && out) *out = *mission;
  return st;
}

grpc::Status SimRunner::CancelMission(const std::string& id, v1::Mission* out) {
  auto mission = std::make_shared<v1::Mission>();
  grpc::Status st = Call(
      [this, id, mission] {
        if (!autonomy_) return grpc::Status(grpc::StatusCode::UNAVAILABLE, "no world yet");
        const bool was_active = missions_.active_id() == id;
        grpc::Status s = missions_.Cancel(id, *autonomy_, SimTime(), "", mission.get());
        if (s.ok() && was_active) {
          StopBase();
          Event("mission", id + " canceled");
          // Readers see the stopped base and no active mission as soon as the call returns.
          PublishState(have_sensors_ ? &last_sensors_ : nullptr);
          PublishStatus();
        }
        return s;
      },
      options_.command_timeout);
  if (st.ok() && out) *out = *mission;
  return st;
}

grpc::Status SimRunner::WithWorld(std::function<void(sim::World&)> fn) {
  return Call(
      [this, fn = std::move(fn)] {
        if (!world_) return grpc::Status(grpc::StatusCode::UNAVAILABLE, "no world yet");
        fn(*world_);
        return grpc::Status::OK;
      },
      options_.command_timeout);
}

std::optional<sim::Scenario> SimRunner::CurrentScenario() {
  auto scenario = std::make_shared<sim::Scenario>();
  grpc::Status st = Call(
      [this, scenario] {
        *scenario = scenario_;
        return grpc::Status::OK;
      },
      options_.command_timeout);
  if (!st.ok()) return std::nullopt;
  return *scenario;
}

void SimRunner::Event(const std::string& kind, const std::string& text) {
  v1::ServerEvent ev;
  ev.set_sim_time(SimTime());
  ev.set_kind(kind);
  ev.set_text(text);
  hub_.PushEvent(std::move(ev));
}

v1::SimulationStatus SimRunner::BuildStatus() {
  v1::SimulationStatus st;
  st.set_sim_time(SimTime());
  st.set_speed(speed_);
  st.set_real_time_factor(paused_ ? 0.0 : rtf_);
  st.set_paused(paused_);
  st.set_scenario_name(scenario_.name);
  st.set_localization_mode(ToProto(scenario_.localization));
  *st.mutable_noise() = ToProto(scenario_.noise);
  st.set_reset_count(reset_count_);
  if (world_ && world_->diverged()) {
    st.set_diverged(true);
    st.set_divergence_reason(world_->divergence_reason());
  }
  const auto now = WallClock::now();
  if (now - last_p99_ > std::chrono::milliseconds(250) && !tick_ms_ring_.empty()) {
    last_p99_ = now;
    std::vector<float> copy = tick_ms_ring_;
    const size_t k = std::min(copy.size() - 1, static_cast<size_t>(0.99 * copy.size()));
    std::nth_element(copy.begin(), copy.begin() + static_cast<long>(k), copy.end());
    tick_p99_ms_ = copy[k];
  }
  st.set_autonomy_tick_ms(last_tick_ms_);
  st.set_autonomy_tick_p99_ms(tick_p99_ms_);
  st.set_emergency_stopped(estop_);
  st.set_active_mission_id(missions_.active_id());
  st.set_viewers(hub_.viewers.load());
  return st;
}

void SimRunner::PublishStatus() {
  hub_.status.Publish(std::make_shared<v1::SimulationStatus>(BuildStatus()));
}

void SimRunner::PublishPoses() {
  if (!world_) return;
  last_pose_pub_ = WallClock::now();
  auto poses = std::make_shared<v1::BodyPoses>();
  ToProto(world_->Poses(), poses.get());
  hub_.poses.Publish(std::move(poses));
}

void SimRunner::PublishMap() {
  if (!autonomy_) return;
  if (autonomy_->map_version() == 0) return;
  // The last identification's tables ride along; a change of them is a new map version
  // (the grid's version plus the number of table changes, so it only grows), published at
  // once rather than at the next map period.
  google::protobuf::RepeatedPtrField<v1::TableObservation> tables;
  for (const auto& t : autonomy_->tables()) ToProto(t, tables.Add());
  std::string fingerprint;
  for (const auto& t : tables) fingerprint += t.SerializeAsString();
  const bool tables_changed = fingerprint != published_tables_;
  if (tables_changed) {
    published_tables_ = std::move(fingerprint);
    ++tables_epoch_;
  }
  const auto now = WallClock::now();
  if (!tables_changed && published_map_version_ != 0 &&
      Seconds(now - last_map_pub_) < options_.map_period)
    return;
  const uint64_t version = autonomy_->map_version() + tables_epoch_;
  if (version == published_map_version_) return;
  last_map_pub_ = now;
  published_map_version_ = version;
  auto snap = std::make_shared<v1::MapSnapshot>();
  ToProto(autonomy_->map(), autonomy_->pose(), snap.get());
  snap->set_version(version);
  *snap->mutable_tables() = std::move(tables);
  hub_.map.Publish(std::move(snap));
}

void SimRunner::PublishState(const autonomy::SensorFrame* sensors) {
  if (!world_ || !autonomy_) return;
  auto st = std::make_shared<v1::RobotState>();
  st->set_sim_time(SimTime());
  const autonomy::PoseEstimate& pose = autonomy_->pose();
  SetPose(st->mutable_estimated_pose(), pose.pose);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) st->add_pose_covariance(pose.covariance(r, c));
  st->mutable_commanded_velocity()->set_forward(commanded_.forward);
  st->mutable_commanded_velocity()->set_lateral(commanded_.lateral);
  st->mutable_commanded_velocity()->set_yaw_rate(commanded_.yaw_rate);
  st->mutable_measured_velocity()->set_forward(pose.velocity.forward);
  st->mutable_measured_velocity()->set_lateral(pose.velocity.lateral);
  st->mutable_measured_velocity()->set_yaw_rate(pose.velocity.yaw_rate);
  if (sensors) {
    for (double a : sensors->wheels.angles) st->add_wheel_angles(a);
    for (double j : sensors->arm.joints) st->add_arm_joints(j);
    st->set_gripper_opening(sensors->arm.gripper_opening);
    st->set_casing_pan(sensors->casing_pan);
  }
  if (arm_targets_)
    for (double j : *arm_targets_) st->add_arm_targets(j);
  st->set_gripper_closed(gripper_closed_);
  st->set_emergency_stopped(estop_);
  st->set_emergency_reason(estop_reason_);
  st->set_localization_mode(ToProto(scenario_.localization));
  if (last_scan_) ToProto(*last_scan_, st->mutable_scan());
  st->set_real_time_factor(paused_ ? 0.0 : rtf_);
  st->set_autonomy_tick_ms(last_tick_ms_);
  st->set_active_mission_id(missions_.active_id());
  st->set_manual_control(manual_active_);
  hub_.state.Publish(std::move(st));
}

}  // namespace youbot::server
