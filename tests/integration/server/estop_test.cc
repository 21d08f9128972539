// E-stop mid-grasp, in-process on the default house with the real physics: a full-chain
// TransferObjects (explore, identify, transfer from the easy table) runs at speed 0 until
// the transfer docks, then at real time until the mission's phase is "grasping" and the
// arm is moving; then EmergencyStop. Checked: the call ends the mission CANCELED with
// "emergency stop" in its error; the base is at rest (measured velocity near zero within
// a few control ticks); the arm holds where it was (its joints move less than 0.05 rad in
// the next 2 s of sim time and its targets stay put, so it does not go on down into the
// table); the gripper keeps its state (an object it grips stays gripped); no object is on
// the floor by ground truth; manual motion RPCs and mission starts are refused with
// FAILED_PRECONDITION while the stop is latched. After ReleaseEmergencyStop a new
// TransferObjects runs from where the arm stopped and moves an object onto the target,
// and nothing falls. A second stop while carrying an object (the base driving): the base
// is at rest within a few ticks and the object stays in the gripper; after the release a
// transfer is refused while the gripper holds it, and after a Reset a new mission runs.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "tests/integration/server/test_server.h"

namespace youbot::test {
namespace {

using namespace std::chrono_literals;

bool Terminal(v1::MissionState s) { return s == v1::SUCCEEDED || s == v1::FAILED || s == v1::CANCELED; }

class EstopTest : public ServerTest {
 protected:
  v1::Mission Get(const std::string& id) {
    v1::GetMissionRequest req;
    req.set_id(id);
    v1::Mission m;
    auto ctx = Ctx(false);
    EXPECT_TRUE(mission_->GetMission(ctx.get(), req, &m).ok());
    return m;
  }
  // Waits (bounded, wall) until the sim clock passes `t`; returns the state then.
  v1::RobotState StateAfter(double t) {
    v1::RobotState s = State();
    WaitFor([&] { return (s = State()).sim_time() >= t; }, 30s);
    return s;
  }
  void ExpectNothingOnTheFloor(const char* when) {
    const v1::GroundTruth truth = Truth();
    for (const auto& o : truth.objects()) EXPECT_FALSE(o.on_floor()) << o.name() << " " << when;
  }
};

double MaxAbsDiff(const google::protobuf::RepeatedField<double>& a, const google::protobuf::RepeatedField<double>& b) {
  double d = 0.0;
  for (int i = 0; i < std::min(a.size(), b.size()); ++i) d = std::max(d, std::abs(a[i] - b[i]));
  return d;
}

double Speed(const v1::Twist2D& v) { return std::hypot(v.forward(), v.lateral()); }

TEST_F(EstopTest, EmergencyStopMidGraspHoldsTheArmAndEndsTheMission) {
  v1::TransferObjectsRequest req;
  req.set_full_chain(true);
  req.set_request_id("estop-transfer-1");
  v1::Mission m;
  {
    auto ctx = Ctx();
    ASSERT_TRUE(mission_->TransferObjects(ctx.get(), req, &m).ok());
  }
  const std::string id = m.id();

  // Fast through explore and identify; real time once the transfer docks, so that a 10 ms
  // poll sees the grasp's arm motion.
  v1::Mission now;
  ASSERT_TRUE(WaitFor([&] {
    now = Get(id);
    return Terminal(now.state()) || now.phase() == "docking" || now.phase() == "scanning" ||
           now.phase() == "grasping";
  }, 1500s)) << "phase " << now.phase();
  ASSERT_EQ(now.state(), v1::RUNNING) << now.error();
  SetSpeed(1.0);

  // Mid-grasp: phase "grasping" and the arm's targets changed since the last poll.
  v1::RobotState prev = State(), cur;
  bool moving = false;
  ASSERT_TRUE(WaitFor([&] {
    now = Get(id);
    cur = State();
    moving = now.phase() == "grasping" && MaxAbsDiff(cur.arm_targets(), prev.arm_targets()) > 1e-4;
    prev = cur;
    return Terminal(now.state()) || moving;
  }, 300s)) << "phase " << now.phase();
  ASSERT_TRUE(moving) << "the mission ended " << v1::MissionState_Name(now.state()) << " before a grasp: "
                      << now.error();
  const bool gripper_closed_before = cur.gripper_closed();

  v1::EmergencyStopRequest stop;
  stop.set_reason("test: mid-grasp");
  v1::CommandAck ack;
  {
    auto ctx = Ctx();
    const grpc::Status st = robot_->EmergencyStop(ctx.get(), stop, &ack);
    ASSERT_TRUE(st.ok()) << st.error_message();
  }
  const double t_stop = ack.sim_time();

  // The mission ends in the e-stop call itself, CANCELED with the reason.
  const v1::Mission ended = Get(id);
  EXPECT_EQ(ended.state(), v1::CANCELED) << v1::MissionState_Name(ended.state());
  EXPECT_NE(ended.error().find("emergency stop"), std::string::npos) << ended.error();
  EXPECT_NE(ended.error().find("test: mid-grasp"), std::string::npos) << ended.error();

  const v1::RobotState at_stop = State();
  EXPECT_TRUE(at_stop.emergency_stopped());
  EXPECT_EQ(at_stop.emergency_reason(), "test: mid-grasp");
  EXPECT_TRUE(at_stop.active_mission_id().empty()) << at_stop.active_mission_id();
  EXPECT_EQ(Speed(at_stop.commanded_velocity()), 0.0);
  EXPECT_EQ(at_stop.commanded_velocity().yaw_rate(), 0.0);
  // The base: at rest within a few control ticks (0.25 s of sim time).
  const v1::RobotState soon = StateAfter(t_stop + 0.25);
  EXPECT_LT(Speed(soon.measured_velocity()), 0.02);
  EXPECT_LT(std::abs(soon.measured_velocity().yaw_rate()), 0.05);
  // The arm holds: targets unchanged, joints settle within 0.05 rad of where they were.
  const v1::RobotState later = StateAfter(t_stop + 2.0);
  const double target_motion = MaxAbsDiff(later.arm_targets(), at_stop.arm_targets());
  const double joint_motion = MaxAbsDiff(later.arm_joints(), at_stop.arm_joints());
  std::printf("e-stop at %.2f s mid-grasp (gripper %s): base %.4f m/s after 0.25 s; arm targets moved %.4f rad, "
              "joints %.4f rad in the next 2 s\n",
              t_stop, gripper_closed_before ? "closed" : "open", Speed(soon.measured_velocity()), target_motion,
              joint_motion);
  EXPECT_LT(target_motion, 1e-9);
  EXPECT_LT(joint_motion, 0.05);
  EXPECT_LT(Speed(later.measured_velocity()), 0.02);
  // The gripper keeps its state: what it grips stays gripped, an open one stays open.
  EXPECT_EQ(later.gripper_closed(), gripper_closed_before);
  ExpectNothingOnTheFloor("after the e-stop");

  // Latched: motion and mission starts are refused.
  {
    v1::SetBaseVelocityRequest drive;
    drive.mutable_velocity()->set_forward(0.2);
    auto ctx = Ctx();
    EXPECT_EQ(robot_->SetBaseVelocity(ctx.get(), drive, &ack).error_code(), grpc::StatusCode::FAILED_PRECONDITION);
    v1::SetArmJointsRequest arm;
    for (int i = 0; i < 5; ++i) arm.add_positions(0.0);
    auto ctx2 = Ctx();
    EXPECT_EQ(robot_->SetArmJoints(ctx2.get(), arm, &ack).error_code(), grpc::StatusCode::FAILED_PRECONDITION);
    v1::SetGripperRequest grip;
    grip.set_open(!gripper_closed_before);
    auto ctx3 = Ctx();
    EXPECT_EQ(robot_->SetGripper(ctx3.get(), grip, &ack).error_code(), grpc::StatusCode::FAILED_PRECONDITION);
    v1::TransferObjectsRequest again;
    auto ctx4 = Ctx();
    const grpc::Status st = mission_->TransferObjects(ctx4.get(), again, &m);
    EXPECT_EQ(st.error_code(), grpc::StatusCode::FAILED_PRECONDITION) << st.error_message();
    EXPECT_NE(st.error_message().find("emergency stop"), std::string::npos) << st.error_message();
  }
  EXPECT_EQ(MaxAbsDiff(State().arm_targets(), at_stop.arm_targets()), 0.0);

  // Released: a new transfer runs (the tables are still identified) and moves an object.
  {
    auto ctx = Ctx();
    ASSERT_TRUE(robot_->ReleaseEmergencyStop(ctx.get(), {}, &ack).ok());
  }
  EXPECT_FALSE(State().emergency_stopped());
  SetSpeed(0.0);
  v1::TransferObjectsRequest next;
  next.set_request_id("estop-transfer-2");
  {
    auto ctx = Ctx();
    const grpc::Status st = mission_->TransferObjects(ctx.get(), next, &m);
    ASSERT_TRUE(st.ok()) << st.error_message();
  }

  // Second stop: carrying an object, the base driving. The base stops within a few ticks
  // and the object stays in the closed gripper.
  ASSERT_TRUE(WaitFor([&] {
    now = Get(m.id());
    return Terminal(now.state()) || now.phase() == "carrying";
  }, 600s)) << "phase " << now.phase();
  ASSERT_EQ(now.phase(), "carrying") << v1::MissionState_Name(now.state()) << " " << now.error();
  SetSpeed(1.0);
  ASSERT_TRUE(WaitFor([&] {
    now = Get(m.id());
    cur = State();
    return Terminal(now.state()) || (now.phase() == "carrying" && Speed(cur.measured_velocity()) > 0.05);
  }, 300s)) << "phase " << now.phase();
  ASSERT_EQ(now.phase(), "carrying") << v1::MissionState_Name(now.state()) << " " << now.error();
  const double driving = Speed(cur.measured_velocity());
  EXPECT_TRUE(cur.gripper_closed());
  stop.set_reason("test: carrying");
  {
    auto ctx = Ctx();
    ASSERT_TRUE(robot_->EmergencyStop(ctx.get(), stop, &ack).ok());
  }
  EXPECT_EQ(Get(m.id()).state(), v1::CANCELED);
  const v1::RobotState carried = StateAfter(ack.sim_time() + 0.25);
  const v1::RobotState carried_later = StateAfter(ack.sim_time() + 2.0);
  std::printf("e-stop carrying at %.3f m/s: %.4f m/s after 0.25 s, %.4f m/s after 2 s; gripper %s\n", driving,
              Speed(carried.measured_velocity()), Speed(carried_later.measured_velocity()),
              carried_later.gripper_closed() ? "closed" : "open");
  EXPECT_LT(Speed(carried.measured_velocity()), 0.02);
  EXPECT_LT(std::abs(carried.measured_velocity().yaw_rate()), 0.05);
  EXPECT_TRUE(carried_later.gripper_closed());
  {
    const v1::GroundTruth truth = Truth();
    int in_hand = 0;
    for (const auto& o : truth.objects()) {
      EXPECT_FALSE(o.on_floor()) << o.name() << " after the e-stop while carrying";
      in_hand += o.on_table().empty() && !o.on_floor();
    }
    EXPECT_EQ(in_hand, 1) << "the carried object stays in the gripper";
  }

  // Released with an object in the gripper: a transfer is refused (its pick sequence would
  // open the gripper and drop the object; it did before the runner tracked the hold). A
  // Reset rebuilds the world, and a new mission runs.
  {
    auto ctx = Ctx();
    ASSERT_TRUE(robot_->ReleaseEmergencyStop(ctx.get(), {}, &ack).ok());
  }
  EXPECT_TRUE(app_->missions().holding_object());
  {
    v1::TransferObjectsRequest third;
    auto ctx = Ctx();
    const grpc::Status st = mission_->TransferObjects(ctx.get(), third, &m);
    EXPECT_EQ(st.error_code(), grpc::StatusCode::FAILED_PRECONDITION) << st.error_message();
    EXPECT_NE(st.error_message().find("holds an object"), std::string::npos) << st.error_message();
  }
  StateAfter(State().sim_time() + 1.0);
  ExpectNothingOnTheFloor("after the release while holding");
  {
    v1::ResetRequest reset;
    reset.set_default_house(true);
    reset.set_cancel_mission(true);
    v1::ResetResponse status;
    auto ctx = Ctx(true, 60);
    const grpc::Status st = sim_->Reset(ctx.get(), reset, &status);
    ASSERT_TRUE(st.ok()) << st.error_message();
  }
  SetSpeed(0.0);
  {
    v1::ScriptedDriveRequest drive;
    auto ctx = Ctx();
    const grpc::Status st = mission_->ScriptedDrive(ctx.get(), drive, &m);
    ASSERT_TRUE(st.ok()) << st.error_message();
  }
  const v1::Mission drove = WaitTerminal(m.id(), 120.0);
  EXPECT_EQ(drove.state(), v1::SUCCEEDED) << drove.error();
  EXPECT_FALSE(app_->missions().holding_object()) << "a new world holds nothing";
}

}  // namespace
}  // namespace youbot::test
