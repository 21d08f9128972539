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

namespace youbot::sim {

// Simulator truth, for tests, benchmarks and the SimulationService only.
struct ObjectTruth {
  std::string name;
  ObjectShape shape = ObjectShape::kBox;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  // box: full extents; cylinder: (d, d, h)
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  double tilt = 0.0;         // rad between the object's axis and world z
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

  // Builds the world of `scenario`. Returns nullptr and sets *error when it cannot.
  static std::unique_ptr<World> Create(const Scenario& scenario, std::string* error);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // Advances physics by one kPhysicsStep, applying the current commands.
  void Step();
  // Sim time in seconds since creation.
  double time() const;

  // Reads every sensor as the autonomy may see it, at a control tick. Takes a lidar scan,
  // reads the encoders, adds GPS per localization mode and delivers a requested depth scan.
  autonomy::SensorFrame ReadSensors();
  // Sets the commands that later Steps apply. Out-of-range values are clamped.
  void Apply(const autonomy::CommandFrame& command);
  // The last commands applied.
  const autonomy::CommandFrame& last_command() const;

  // Ground truth, for evaluation only.
  GroundTruth Truth() const;
  // The model's geoms, for viewers.
  SceneDescription Scene() const;
  // Every body's world pose, for viewers.
  BodyPoses Poses() const;

  // True once physics produced a NaN or MuJoCo raised a warning; Reset recovers.
  bool diverged() const;
  const std::string& divergence_reason() const;

  const Scenario& scenario() const;

 private:
  struct Impl;
  explicit World(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace youbot::sim

#endif  // YOUBOT_SIM_WORLD_WORLD_H_
