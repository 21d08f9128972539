// Seeded house generator: outer walls, a corridor, rooms with doors, 3 tables with room
// around them (empty, easy, hard), their objects and a robot start in free space.
//
// Deterministic per seed and options: every random draw comes from one std::mt19937
// seeded with `seed`, turned into numbers by this module's own (portable) mapping.
#ifndef YOUBOT_SIM_SCENARIO_GENERATOR_H_
#define YOUBOT_SIM_SCENARIO_GENERATOR_H_

#include <cstdint>

#include "sim/scenario/scenario.h"

namespace youbot::sim {

struct GeneratorOptions {
  double width = 15.0;            // m, outer extent along x
  double depth = 15.0;            // m, outer extent along y
  double wall_thickness = 0.1;    // m
  double wall_height = 0.5;       // m
  double door_width_min = 1.0;    // m, free gap of a door
  double door_width_max = 1.2;    // m
  double table_clearance = 1.0;   // m of free floor between a table's edge and any wall
  double start_clearance = 0.8;   // m between the robot start and any wall
  int objects_per_table = 5;
  LocalizationMode localization = LocalizationMode::kGpsAlways;
  Noise noise;                    // noise.seed is replaced by the generator's seed
};

// Generates a house. The house is centred on the world origin.
Scenario GenerateHouse(uint32_t seed, const GeneratorOptions& options = {});

// Distance from point p to wall w's box footprint (0 inside), in the xy plane.
double DistanceToWall(const Wall& w, const Eigen::Vector2d& p);

}  // namespace youbot::sim

#endif  // YOUBOT_SIM_SCENARIO_GENERATOR_H_
