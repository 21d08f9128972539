# sim/: MuJoCo world, youBot model, sensors with noise, scenarios, ground truth.
