#include "sim/sim_robot_io.h"

namespace youbot::sim {

const autonomy::SensorFrame& SimRobotIO::Tick() {
  frame_ = world_.ReadSensors();
  return frame_;
}

void SimRobotIO::StepControlPeriod() {
  for (int i = 0; i < World::kStepsPerTick; ++i) world_.Step();
}

}  // namespace youbot::sim
