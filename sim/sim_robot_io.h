// SimRobotIO: the autonomy's RobotIO over a simulated World.
//
// The owner of the sim thread calls Tick() once per control period (after stepping the
// world); Sensors() then returns that tick's frame until the next Tick(). Command()
// forwards to World::Apply, so commands take effect on the next physics step.
#ifndef YOUBOT_SIM_SIM_ROBOT_IO_H_
#define YOUBOT_SIM_SIM_ROBOT_IO_H_

#include "server/autonomy/io/robot_io.h"
#include "sim/world/world.h"

namespace youbot::sim {

class SimRobotIO final : public autonomy::RobotIO {
 public:
  // `world` must outlive this object.
  explicit SimRobotIO(World& world) : world_(world) {}

  const autonomy::SensorFrame& Sensors() const override { return frame_; }
  void Command(const autonomy::CommandFrame& command) override { world_.Apply(command); }

  // Reads the world's sensors into the frame Sensors() returns.
  const autonomy::SensorFrame& Tick();
  // Steps the world through one control period (World::kStepsPerTick physics steps).
  void StepControlPeriod();

  World& world() { return world_; }

 private:
  World& world_;
  autonomy::SensorFrame frame_;
};

}  // namespace youbot::sim

#endif  // YOUBOT_SIM_SIM_ROBOT_IO_H_
