// World: the simulated house and youBot in MuJoCo, seen from outside.
//
// A World owns one mjModel/mjData pair built from a Scenario. It steps physics, turns
// the autonomy's CommandFrame into actuator targets, produces the robot's sensor
// readings (with the scenario's noise and localization mode), and reports ground truth
// for evaluation. It is not thread-safe: one thread (the server's sim thread) owns it.
#ifndef YOUBOT_SIM_WORLD_WORLD_H_
#define YOUBOT_SIM_WORLD_WORLD_H_

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sim/scenario/scenario.h"
#include "server/autonomy/io/robot_io.h"

struct mjModel_;
struct mjData_;

namespace youbot::sim {

// Conventions of the simulated sensors (what the autonomy may rely on):
//
// Wheels (order fl, fr, rl, rr; a positive angle rolls the wheel forward). The encoders
// integrate the mecanum inverse kinematics of the base's actual motion each physics step,
// each increment scaled by (1 + N(0, noise.wheel_slip)). With base-frame velocity
// (vx forward, vy left, wz counter-clockwise), r = kWheelRadius, l = kWheelLx + kWheelLy:
//   w_fl = (vx - vy - l wz) / r      w_fr = (vx + vy + l wz) / r
//   w_rl = (vx + vy - l wz) / r      w_rr = (vx - vy + l wz) / r
// so the forward kinematics (odometry) are
//   vx = r/4 ( w_fl + w_fr + w_rl + w_rr)
//   vy = r/4 (-w_fl + w_fr + w_rl - w_rr)
//   wz = r/(4 l) (-w_fl + w_fr - w_rl + w_rr)
//
// Lidar: kLidarRays rays over kLidarFov, centred on the laser's x axis, counter-clockwise
// (angle_min = -kLidarFov/2); range noise N(0, noise.lidar_range_stddev); no hit within
// kLidarRange reads kLidarRange. The laser sits at LidarScan::mount in the base frame.
//
// Depth: an N x N grid of rays (N = depth_resolution(), 64 by default) through a square
// pinhole view of the requested angle, looking along the casing's x axis; row-major, rows
// top to bottom, columns left to right. Points hit within kDepthRange are returned in the
// base frame, range noise N(0, noise.depth_stddev) along each ray.
//
// GPS: kGpsAlways gives position and yaw at every tick; kGpsPeriodic gives yaw at every tick
// and position at t = 0 and then once per kGpsPeriod; kNone gives neither.

// Simulator truth, for tests, benchmarks and the SimulationService only.
struct ObjectTruth {
  std::string name;
  ObjectShape shape = ObjectShape::kBox;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  // box: full extents; cylinder: (d, d, h)
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  double tilt = 0.0;         // rad between the object's axis and world z (0..pi/2: either end up)
  std::string on_table;      // the table it rests on, or empty
  bool on_floor = false;
};

struct GroundTruth {
  double time = 0.0;
  Eigen::Vector3d robot_pose = Eigen::Vector3d::Zero();  // (x, y, yaw) in the world
  std::vector<ObjectTruth> objects;
  uint64_t wall_contacts = 0;   // new robot-to-wall/table contacts since Reset
  uint64_t contact_steps = 0;   // physics steps with any such contact
};

// A geom of the model for viewers: MuJoCo type, body index, half sizes, local pose, colour.
struct SceneGeom {
  int type = 0;  // mjtGeom value
  int body = 0;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  std::array<float, 4> rgba{1, 1, 1, 1};
  std::string name;
};

struct SceneDescription {
  std::vector<std::string> body_names;
  std::vector<SceneGeom> geoms;
};

// World poses of every body, index-aligned with SceneDescription::body_names.
struct BodyPoses {
  double time = 0.0;
  std::vector<Eigen::Vector3f> positions;
  std::vector<Eigen::Quaternionf> orientations;
};

class World {
 public:
  static constexpr double kPhysicsStep = 0.002;   // s
  static constexpr double kControlPeriod = 0.05;  // s, one autonomy tick
  static constexpr int kStepsPerTick = 25;         // kControlPeriod / kPhysicsStep

  static constexpr double kWheelRadius = 0.0475;  // m
  static constexpr double kWheelLx = 0.235;       // m, mecanum half wheelbase
  static constexpr double kWheelLy = 0.15;        // m, mecanum half track
  static constexpr double kMaxLinearSpeed = 0.8;  // m/s, per axis
  static constexpr double kMaxYawRate = 2.0;      // rad/s
  static constexpr double kMaxLinearAccel = 1.5;  // m/s^2, per axis
  static constexpr double kMaxYawAccel = 4.0;     // rad/s^2
  static constexpr int kLidarRays = 684;
  static constexpr double kLidarFov = 4.18879020478639098;  // rad, 240 deg
  static constexpr double kLidarRange = 5.0;                // m
  static constexpr double kDepthRange = 5.0;                // m
  static constexpr double kDepthViewDefault = 0.78539816339744831;  // rad, pi/4
  static constexpr double kGpsPeriod = 60.0;                        // s

  // The folder holding youbot.xml and physics_options.xml: $YOUBOT_SIM_DIR/models when that
  // variable is set, else the source tree's sim/models.
  static std::string ModelsDir();
  // The MJCF text of a scenario's world (it includes the robot model from ModelsDir()).
  static std::string BuildMjcf(const Scenario& scenario);

  // Builds the world of `scenario`. Returns nullptr and sets *error when it cannot.
  static std::unique_ptr<World> Create(const Scenario& scenario, std::string* error);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // Advances physics by one kPhysicsStep, applying the current commands.
  void Step();
  // Sim time in seconds since creation or the last Reset.
  double time() const;
  // Back to the scenario's initial state: time 0, robot at its start, objects in place,
  // commands, encoders, contact counters and divergence cleared, noise reseeded.
  void Reset();

  // Reads every sensor as the autonomy may see it, at a control tick. Takes a lidar scan,
  // reads the encoders, adds GPS per localization mode and delivers a requested depth scan.
  autonomy::SensorFrame ReadSensors();
  // Sets the commands that later Steps apply. Out-of-range values are clamped.
  void Apply(const autonomy::CommandFrame& command);
  // The last commands applied.
  const autonomy::CommandFrame& last_command() const;

  // One lidar scan of the current state, with noise (ReadSensors calls this).
  autonomy::LidarScan ScanLidar();
  // One depth scan of the current state, with noise, at `view_angle` (rad, clamped to
  // [0.01, pi/2]).
  autonomy::DepthCloud ScanDepth(double view_angle);
  // Rays per side of the depth grid (clamped to 2..256).
  void set_depth_resolution(int rays_per_side);
  int depth_resolution() const;

  // Object sleeping (on by default): objects that have come to rest farther than about
  // 1.8 m from the robot are frozen where they settled, their contacts off, and wake when
  // the robot comes within 1.5 m or a moving object comes near. Resting contacts are most of
  // a step's cost; frozen objects cost almost nothing.
  void set_object_sleeping(bool enabled);
  bool object_sleeping() const;
  int sleeping_objects() const;

  // Ground truth, for evaluation only.
  GroundTruth Truth() const;
  // The true base pose (x, y, yaw) alone, for evaluation only: Truth().robot_pose without
  // the objects.
  Eigen::Vector3d TrueRobotPose() const;
  // The model's geoms, for viewers.
  SceneDescription Scene() const;
  // Every body's world pose, for viewers.
  BodyPoses Poses() const;

  // True once physics produced a NaN or MuJoCo raised a warning; Reset recovers. Once
  // diverged, Step does nothing (MuJoCo's own recovery would teleport the robot).
  bool diverged() const;
  const std::string& divergence_reason() const;

  const Scenario& scenario() const;

  // The underlying MuJoCo model and data, for tests and benchmarks (read only).
  const mjModel_* model() const;
  const mjData_* data() const;
  // For tests that perturb the state (e.g. to provoke divergence).
  mjData_* mutable_data();

 private:
  struct Impl;
  explicit World(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace youbot::sim

#endif  // YOUBOT_SIM_WORLD_WORLD_H_
