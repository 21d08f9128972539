// SimRunner: the one sim thread. It owns the World and the Autonomy.
//
// Every 2 ms physics step; every 50 ms of sim time it reads the sensors, runs
// Autonomy::Observe, ticks the mission runner (which calls Act for the active mission)
// or applies the manual command, and publishes snapshots to the Hub. Sim time is paced
// to `speed` x wall time (0 = as fast as possible) and can be paused.
//
// Other threads never touch the World: they call the methods below, which post a
// closure to the sim thread's mailbox and wait (bounded) for its answer.
//
// Dead man: a manual base velocity stops when no SetBaseVelocity arrived for 0.5 s of
// WALL time (what a remote driver experiences, whatever the sim speed).
// Emergency stop: zero base velocity, ends the mission CANCELED ("emergency stop: ...")
// with no wind-down, the arm holding its last setpoint and the gripper its last command
// (a gripped object stays gripped); rejects motion commands and mission starts until
// ReleaseEmergencyStop; it survives Reset. (server/runtime/README.md)
#ifndef YOUBOT_SERVER_RUNTIME_SIM_RUNNER_H_
#define YOUBOT_SERVER_RUNTIME_SIM_RUNNER_H_

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <grpcpp/support/status.h>

#include "server/autonomy/autonomy.h"
#include "server/missions/mission_runner.h"
#include "server/runtime/hub.h"
#include "sim/scenario/scenario.h"
#include "sim/world/occupancy_truth.h"
#include "sim/world/world.h"
#include "youbot/v1/mission.pb.h"
#include "youbot/v1/simulation.pb.h"

namespace youbot::server {

struct SimRunnerOptions {
  sim::Scenario scenario;                         // the first world
  double speed = 1.0;                             // real-time factor, 0 = flat out
  double deadman_timeout = 0.5;                   // s of wall time
  double pose_period = 0.02;                      // s of wall time between BodyPoses
  double map_period = 0.25;                       // s of wall time between map snapshots
  std::chrono::milliseconds command_timeout{5000};  // how long a caller waits for the sim
  std::chrono::milliseconds reset_timeout{60000};
};

// What a Reset rebuilds from. Unset parts keep the current scenario's values.
struct ResetSpec {
  std::optional<sim::Scenario> scenario;      // nullopt: the current scenario again
  std::optional<sim::LocalizationMode> mode;  // overrides the scenario's mode
  v1::NoiseConfig noise;                      // set fields override the scenario's noise
  bool cancel_mission = false;                // else a running mission -> FAILED_PRECONDITION
};

// The answer to a robot command.
struct Ack {
  grpc::Status status;
  double sim_time = 0.0;
  std::string message;
};

class SimRunner {
 public:
  using TaskFactory = std::function<std::unique_ptr<MissionTask>()>;

  SimRunner(Hub& hub, MissionRunner& missions, SimRunnerOptions options);
  ~SimRunner();
  SimRunner(const SimRunner&) = delete;
  SimRunner& operator=(const SimRunner&) = delete;

  // Starts the sim thread and builds the first world; an error when it cannot be built.
  grpc::Status Start();
  // Stops the robot and the sim thread. Idempotent.
  void Stop();

  // Robot commands (validated by the caller; the sim clamps what reaches actuators).
  Ack SetBaseVelocity(const autonomy::BaseVelocity& velocity);
  Ack SetArmJoints(const std::array<double, 5>& positions);
  Ack SetGripper(bool open);
  Ack SetCasingPan(double pan);
  Ack EmergencyStop(const std::string& reason);
  Ack ReleaseEmergencyStop();

  // Simulation control.
  grpc::Status Reset(ResetSpec spec, v1::SimulationStatus* out);
  grpc::Status SetSpeed(double speed, v1::SimulationStatus* out);
  grpc::Status Pause(v1::SimulationStatus* out);
  grpc::Status Resume(v1::SimulationStatus* out);
  // Ground truth, with the autonomy's current map scored against the true occupancy
  // raster (coverage of the reachable free area) and the robot's wall/table contacts.
  // The pose error pairs the estimate with the true base pose of the physics step whose
  // sensors the last control tick read (the estimate's instant, up to one 50 ms tick ago),
  // and robot_pose is that pose, so a moving robot adds no lag to the error.
  grpc::Status GroundTruth(v1::GroundTruth* out);

  // Missions: queued here so the start is ordered with e-stop and reset.
  // OK when the current world's map has been explored to the end (an Explore, or an
  // identification that explored first, succeeded since the last Reset); otherwise
  // FAILED_PRECONDITION saying what to do.
  grpc::Status RequireExploredMap();
  // OK when the current world's autonomy holds tables from an identification since the
  // last Reset, copied into *tables when given; otherwise FAILED_PRECONDITION saying what
  // to do.
  grpc::Status RequireIdentifiedTables(std::vector<autonomy::TableReport>* tables = nullptr);

  grpc::Status StartMission(v1::MissionKind kind, const std::string& request_id,
                            TaskFactory factory, v1::Mission* out);
  grpc::Status CancelMission(const std::string& id, v1::Mission* out);

  // The scenario of the current world (a copy, taken through the mailbox).
  std::optional<sim::Scenario> CurrentScenario();

  // Runs `fn` on the sim thread with the World, for tests (e.g. to provoke divergence).
  grpc::Status WithWorld(std::function<void(sim::World&)> fn);

  Hub& hub() { return hub_; }
  MissionRunner& missions() { return missions_; }

 private:
  using WallClock = std::chrono::steady_clock;

  // Runs `fn` on the sim thread and waits for it; UNAVAILABLE when the sim does not answer.
  grpc::Status Call(std::function<grpc::Status()> fn, std::chrono::milliseconds timeout);
  Ack CallAck(std::function<grpc::Status()> fn);
  // Runs `change` on the sim thread, publishes the status and returns it in `out`.
  grpc::Status ChangeStatus(std::function<void()> change, v1::SimulationStatus* out);
  bool Post(std::function<void()> fn);
  void Loop();
  void DrainMailbox();

  // --- everything below runs on the sim thread only ---
  grpc::Status DoReset(ResetSpec spec);
  void ControlTick();
  void ApplyCommand(const autonomy::CommandFrame& command);
  void StopBase();
  void CheckDeadman(WallClock::time_point now);
  void OnDivergence();
  void Reanchor();
  grpc::Status MotionAllowed(const char* what) const;
  double SimTime() const;
  void PublishState(const autonomy::SensorFrame* sensors);
  void PublishStatus();
  void PublishPoses();
  void PublishMap();
  void Event(const std::string& kind, const std::string& text);
  v1::SimulationStatus BuildStatus();

  Hub& hub_;
  MissionRunner& missions_;
  const SimRunnerOptions options_;

  std::thread thread_;
  std::atomic<bool> running_{false};
  std::atomic<bool> stop_{false};
  std::mutex mb_mu_;
  std::condition_variable mb_cv_;
  std::deque<std::function<void()>> mailbox_;

  // Sim-thread state.
  std::unique_ptr<sim::World> world_;
  std::unique_ptr<autonomy::Autonomy> autonomy_;
  sim::Scenario base_scenario_;  // as given, before overrides
  sim::Scenario scenario_;       // what the world was built from
  std::optional<sim::OccupancyTruth> occupancy_truth_;  // of scenario_, built on first use
  uint64_t reset_count_ = 0;
  int64_t steps_ = 0;
  double speed_ = 1.0;
  bool paused_ = false;
  WallClock::time_point anchor_wall_{};
  double anchor_sim_ = 0.0;
  bool estop_ = false;
  std::string estop_reason_;
  bool manual_active_ = false;
  autonomy::BaseVelocity manual_;
  WallClock::time_point last_manual_{};
  autonomy::BaseVelocity commanded_;
  std::optional<std::array<double, 5>> arm_targets_;
  bool gripper_closed_ = false;
  double casing_pan_target_ = 0.0;
  std::optional<autonomy::LidarScan> last_scan_;
  autonomy::SensorFrame last_sensors_;
  // The true base pose (x, y, yaw) when the last control tick read the sensors: the instant
  // of the autonomy's estimate. For GroundTruth only; it never reaches the autonomy.
  Eigen::Vector3d estimate_truth_ = Eigen::Vector3d::Zero();
  bool have_sensors_ = false;
  bool divergence_handled_ = false;
  double last_tick_ms_ = 0.0;
  std::vector<float> tick_ms_ring_;
  size_t tick_ms_next_ = 0;
  double tick_p99_ms_ = 0.0;
  WallClock::time_point last_p99_{};
  std::deque<std::pair<WallClock::time_point, double>> rtf_samples_;
  double rtf_ = 0.0;
  WallClock::time_point last_pose_pub_{};
  WallClock::time_point last_map_pub_{};
  uint64_t published_map_version_ = 0;
  std::string published_tables_;  // the tables in the last snapshot, serialized
  uint64_t tables_epoch_ = 0;     // table changes since Reset, added to the map version
};

}  // namespace youbot::server

#endif  // YOUBOT_SERVER_RUNTIME_SIM_RUNNER_H_
