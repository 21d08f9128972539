// Scenario: a house, its tables and objects, the robot's start, localization and noise.
//
// Scenarios are JSON documents (see sim/scenarios/README.md for the schema). Loading
// validates every field and, on a bad document, reports the JSON path of the first bad
// field; it never throws out of this API and never crashes on hostile input.
#ifndef YOUBOT_SIM_SCENARIO_SCENARIO_H_
#define YOUBOT_SIM_SCENARIO_SCENARIO_H_

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace youbot::sim {

enum class LocalizationMode { kGpsAlways, kGpsPeriodic, kNone };
enum class TableKind { kEmpty, kEasy, kHard };
enum class ObjectShape { kBox, kCylinder };

struct Wall {
  Eigen::Vector2d start = Eigen::Vector2d::Zero();  // m
  Eigen::Vector2d end = Eigen::Vector2d::Zero();    // m
  double thickness = 0.1;                           // m
  double height = 0.5;                              // m
};

struct Table {
  std::string name;
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  TableKind kind = TableKind::kEmpty;
  double radius = 0.40;   // m
  double height = 0.185;  // m
};

struct Object {
  std::string name;
  ObjectShape shape = ObjectShape::kBox;
  Eigen::Vector3d size{0.05, 0.05, 0.10};   // box: full extents; cylinder: (d, d, h)
  std::array<float, 4> rgba{0.8f, 0.2f, 0.2f, 1.0f};
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // centre, world frame
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();       // roll, pitch, yaw (rad)
  std::string table;                                   // the table it starts on
};

struct Noise {
  double lidar_range_stddev = 0.005;  // m
  double wheel_slip = 0.01;           // relative stddev per wheel per physics step
  double depth_stddev = 0.002;        // m
  uint32_t seed = 1;
};

struct Scenario {
  std::string name = "unnamed";
  std::vector<Wall> walls;
  std::vector<Table> tables;
  std::vector<Object> objects;
  Eigen::Vector3d robot_start = Eigen::Vector3d::Zero();  // (x, y, yaw)
  LocalizationMode localization = LocalizationMode::kGpsAlways;
  Noise noise;
};

// The outcome of parsing: a scenario, or an error naming the bad field's JSON path.
struct ScenarioResult {
  std::optional<Scenario> scenario;
  std::string error;  // e.g. "tables[2].center: expected an array of 2 numbers"
};

// Largest scenario document accepted, in bytes.
inline constexpr size_t kMaxScenarioBytes = 4 << 20;

// Parses and validates a scenario JSON document.
ScenarioResult ParseScenario(const std::string& json_text);
// Reads and parses a scenario file.
ScenarioResult LoadScenarioFile(const std::string& path);
// Serialises a scenario to JSON that ParseScenario accepts.
std::string ScenarioToJson(const Scenario& scenario);

// The folder of bundled scenarios: $YOUBOT_SIM_DIR/scenarios when that variable is set,
// else the source tree's sim/scenarios.
std::string ScenariosDir();
// The default house, sim/scenarios/default_house.json in ScenariosDir().
std::string DefaultScenarioPath();

}  // namespace youbot::sim

#endif  // YOUBOT_SIM_SCENARIO_SCENARIO_H_
