// Sim speed: the real-time factor stepping the default house with the lidar at 20 Hz,
// beside raw physics stepping alone, both measured in this run.
#include <chrono>
#include <cstdio>
#include <string>

#include "sim/scenario/scenario.h"
#include "sim/world/world.h"
#include "tests/bench/bench_table.h"
#include "tests/bench/suites.h"

namespace youbot::bench {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

}  // namespace

bool RunSimSpeed(const BenchOptions& options) {
  const sim::ScenarioResult loaded = sim::LoadScenarioFile(options.default_house);
  if (!loaded.scenario) {
    std::fprintf(stderr, "sim bench: %s\n", loaded.error.c_str());
    return false;
  }
  const double sim_seconds = options.quick ? 10.0 : 60.0;
  const int ticks = static_cast<int>(sim_seconds / sim::World::kControlPeriod);
  const int steps_per_tick = static_cast<int>(sim::World::kControlPeriod / sim::World::kPhysicsStep + 0.5);

  auto run = [&](bool with_sensors) -> double {
    std::string error;
    auto world = sim::World::Create(*loaded.scenario, &error);
    if (!world) {
      std::fprintf(stderr, "sim bench: %s\n", error.c_str());
      return 0.0;
    }
    autonomy::CommandFrame command;
    command.base.forward = 0.3;
    command.base.yaw_rate = 0.2;
    world->Apply(command);
    const auto start = Clock::now();
    for (int tick = 0; tick < ticks; ++tick) {
      if (with_sensors) world->ReadSensors();
      for (int i = 0; i < steps_per_tick; ++i) world->Step();
    }
    return world->time() / Seconds(start);
  };

  const double raw = run(false);
  const double with_lidar = run(true);
  BenchTable table("Sim speed (default house, " + std::to_string(static_cast<int>(sim_seconds)) +
                   " s of sim time)");
  table.Add("real-time factor, physics + lidar at 20 Hz", with_lidar, "x", "raw mj_step alone", raw);
  table.Print();
  return raw > 0.0 && with_lidar > 0.0;
}

}  // namespace youbot::bench
