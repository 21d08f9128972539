// GetGroundTruth's pose error compares the estimate with the truth of the same instant:
// the true base pose of the physics step whose sensors the last control tick read, not
// the pose of the current physics step (up to one 50 ms tick later, when a moving robot
// has gone on by its speed times the lag).
#include <cmath>
#include <thread>

#include "test_server.h"

namespace youbot::test {
namespace {
using namespace std::chrono_literals;

double Wrap(double a) { return std::remainder(a, 2 * M_PI); }

// In GPS_ALWAYS the estimate is the exact true pose of its tick, so while the robot drives
// and turns fast the reported error must stay at zero; with the lag it showed up to
// 0.3 m/s x 50 ms = 1.5 cm and 1.2 rad/s x 50 ms = 3.4 deg.
TEST_F(ServerTest, GroundTruthErrorIsTheEstimateAgainstTheTruthOfTheSameInstant) {
  SetSpeed(1.0);
  const v1::GroundTruth before = Truth();
  v1::SetBaseVelocityRequest req;
  req.mutable_velocity()->set_forward(0.3);   // a circle of 0.25 m radius around the start
  req.mutable_velocity()->set_yaw_rate(1.2);
  int samples = 0;
  double turned = 0.0;    // rad, while sampled (robot_pose changes once per tick)
  double sampled_time = 0.0;  // s of sim time
  double max_position_error = 0.0;
  double max_heading_error = 0.0;
  double max_pair_error = 0.0;
  v1::GroundTruth previous = before;
  for (int i = 0; i < 20; ++i) {  // 20 commands 100 ms of wall time apart, ~2 s of driving
    v1::CommandAck ack;
    auto ctx = Ctx();
    ASSERT_TRUE(robot_->SetBaseVelocity(ctx.get(), req, &ack).ok());
    for (int k = 0; k < 4; ++k) {
      std::this_thread::sleep_for(23ms);  // samples fall at any phase of the 50 ms tick
      const v1::GroundTruth t = Truth();
      ++samples;
      const double dt = t.sim_time() - previous.sim_time();
      const double dyaw = Wrap(t.robot_pose().yaw() - previous.robot_pose().yaw());
      previous = t;
      if (i < 5) continue;  // accelerating
      turned += dyaw;
      sampled_time += dt;
      max_position_error = std::max(max_position_error, t.position_error());
      max_heading_error = std::max(max_heading_error, t.heading_error());
      // robot_pose is the truth of the estimate's instant too: the estimate carried into
      // the world through the map frame lands on it.
      const auto& o = t.map_origin_in_world();
      const auto& e = t.estimated_pose();
      const double wx = o.x() + std::cos(o.yaw()) * e.x() - std::sin(o.yaw()) * e.y();
      const double wy = o.y() + std::sin(o.yaw()) * e.x() + std::cos(o.yaw()) * e.y();
      max_pair_error = std::max(max_pair_error,
                                std::hypot(wx - t.robot_pose().x(), wy - t.robot_pose().y()));
    }
  }
  const v1::GroundTruth after = Truth();
  EXPECT_GT(std::abs(Wrap(after.robot_pose().yaw() - before.robot_pose().yaw())) +
                std::hypot(after.robot_pose().x() - before.robot_pose().x(),
                           after.robot_pose().y() - before.robot_pose().y()),
            0.3)
      << "the robot did not move";
  ASSERT_GT(sampled_time, 0.5);
  EXPECT_GT(std::abs(turned) / sampled_time, 0.8) << "the robot was not turning while sampled";
  EXPECT_LT(max_position_error, 0.002) << "over " << samples << " samples";
  EXPECT_LT(max_heading_error, 0.002) << "over " << samples << " samples";
  EXPECT_LT(max_pair_error, 0.002);
}

}  // namespace
}  // namespace youbot::test
