// The manipulation planner in physics: docked side-on to the table (base teleported to the
// planner's dock pose), the arm runs the planned joint trajectories through its position
// servos: open, joint move to the pre-grasp, approach along the gripper axis, close
// (force-limited), check the hold by the finger gap, lift, move over a free placement spot
// on the same table, lower, release, retreat, return to the upright pose. The object
// estimates are built from the true poses (ground truth is fine in this test); perception is
// tested elsewhere.
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "server/autonomy/manipulation/arm_motion.h"
#include "server/autonomy/manipulation/grasp_planner.h"

#ifndef YOUBOT_SOURCE_DIR
#error "YOUBOT_SOURCE_DIR must point at the repository root"
#endif

namespace youbot::autonomy::manipulation {
namespace {

constexpr double kPi = 3.14159265358979323846;
const TableEstimate kTable{{0.0, 0.0}, 0.4, 0.185};

struct Outcome {
  bool grasp_planned = false, held = false, place_planned = false;
  std::string reason;
  double gap = 0;          // m between the pads while holding
  double lifted = 0;       // m the object rose
  double tilt_after = 0;   // rad
  double z_after = 0;      // m
  double spot_error = 0;   // m, horizontal
};

class ManipulationPhysicsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string path = std::string(YOUBOT_SOURCE_DIR) + "/sim/models/grasp_test_scene.xml";
    char error[1000] = "";
    model_ = mj_loadXML(path.c_str(), nullptr, error, sizeof(error));
    ASSERT_NE(model_, nullptr) << path << ": " << error;
    data_ = mj_makeData(model_);
    const char* arm[5] = {"arm_j1", "arm_j2", "arm_j3", "arm_j4", "arm_j5"};
    for (int i = 0; i < 5; ++i) {
      arm_act_[i] = mj_name2id(model_, mjOBJ_ACTUATOR, arm[i]);
      arm_qpos_[i] = Qpos(arm[i]);
    }
    finger_act_[0] = mj_name2id(model_, mjOBJ_ACTUATOR, "finger_left");
    finger_act_[1] = mj_name2id(model_, mjOBJ_ACTUATOR, "finger_right");
    finger_qpos_[0] = Qpos("finger_left");
    finger_qpos_[1] = Qpos("finger_right");
    mj_forward(model_, data_);
  }
  void TearDown() override {
    if (data_) mj_deleteData(data_);
    if (model_) mj_deleteModel(model_);
  }

  int Qpos(const char* joint) const { return model_->jnt_qposadr[mj_name2id(model_, mjOBJ_JOINT, joint)]; }
  void PlaceBase(const Eigen::Vector3d& pose) {
    data_->qpos[Qpos("base_x")] = pose.x();
    data_->qpos[Qpos("base_y")] = pose.y();
    data_->qpos[Qpos("base_yaw")] = pose.z();
    for (const char* a : {"base_vx", "base_vy", "base_vyaw"}) data_->ctrl[mj_name2id(model_, mjOBJ_ACTUATOR, a)] = 0;
    mj_forward(model_, data_);
  }
  Eigen::Vector3d BodyPos(int body) const { return Eigen::Map<const Eigen::Vector3d>(data_->xpos + 3 * body); }
  double Tilt(int body) const { return std::acos(std::clamp(data_->xmat[9 * body + 8], -1.0, 1.0)); }
  JointVector Arm() const {
    JointVector q;
    for (int i = 0; i < 5; ++i) q[i] = data_->qpos[arm_qpos_[i]];
    return q;
  }
  double Gap() const { return data_->qpos[finger_qpos_[0]] + data_->qpos[finger_qpos_[1]] + 0.002; }
  void SetFingers(double each) {
    data_->ctrl[finger_act_[0]] = each;
    data_->ctrl[finger_act_[1]] = each;
  }
  void Run(double seconds) {
    const int steps = static_cast<int>(std::lround(seconds / model_->opt.timestep));
    for (int i = 0; i < steps; ++i) mj_step(model_, data_);
  }
  // Streams a trajectory to the arm servos, then lets it settle.
  void Execute(const JointTrajectory& t, double settle = 0.3) {
    const int steps = static_cast<int>(std::ceil(t.duration() / model_->opt.timestep));
    for (int i = 0; i <= steps; ++i) {
      const JointVector q = t.Sample(i * model_->opt.timestep);
      for (int j = 0; j < 5; ++j) data_->ctrl[arm_act_[j]] = q[j];
      mj_step(model_, data_);
    }
    Run(settle);
  }

  perception::ObjectEstimate Truth(int body, double height, perception::ObjectShape shape) const {
    perception::ObjectEstimate o;
    o.center = BodyPos(body);
    o.height = o.length = height;
    o.shape = shape;
    o.posture = perception::ObjectPosture::kStanding;
    const double* m = data_->xmat + 9 * body;
    o.yaw = std::remainder(std::atan2(m[3], m[0]), kPi / 2);
    return o;
  }

  // Picks `body` from the table and sets it down at a free spot; `others` are the table-top
  // positions to keep clear of.
  Outcome PickAndPlace(int body, double height, perception::ObjectShape shape, std::vector<Eigen::Vector2d>* others) {
    return PickAndPlace(body, Truth(body, height, shape), others);
  }
  // The same for the estimate `object` of `body`; a lying one is stood up (PlanStandUp).
  Outcome PickAndPlace(int body, const perception::ObjectEstimate& object, std::vector<Eigen::Vector2d>* others) {
    Outcome out;
    const ArmKinematics k;
    const ArmMotionPlanner planner(k);
    const double bearing = DockBearing(kTable, object);
    const Eigen::Vector3d base = DockPose(kTable, bearing);
    PlaceBase(base);
    Run(0.2);
    ArmWorld world;
    world.robot = RobotBody();
    world.tables.push_back({MapToBase(base, {0, 0, 0}).head<2>(), kTable.radius, kTable.height});

    const GraspPlan g = PlanGrasp(object, base, kTable, planner, Arm());
    out.grasp_planned = g.ok;
    if (!g.ok) {
      out.reason = g.reason;
      return out;
    }
    std::printf("grasp: %s, pitch %.1f deg, roll %.1f deg, bearing %.2f rad\n", ToString(g.kind),
                g.grasp.pitch * 180 / kPi, g.grasp.roll * 180 / kPi, bearing);
    SetFingers(0.04);
    const MotionResult to_pre = planner.JointMove(Arm(), g.q_pre, world);
    EXPECT_TRUE(to_pre.ok) << to_pre.error;
    Execute(to_pre.trajectory, 0.5);
    Execute(g.approach, 0.5);
    SetFingers(0.0);
    Run(1.0);
    out.gap = Gap();
    out.held = IsHeld(out.gap, g);
    const double z0 = BodyPos(body).z();
    Execute(g.lifting, 0.5);
    out.lifted = BodyPos(body).z() - z0;
    if (!out.held) {
      out.reason = "not held";
      return out;
    }
    // A free spot near the arm, clear of the other objects and of where this one stood.
    std::vector<Eigen::Vector2d> avoid = *others;
    avoid.push_back(object.center.head<2>());
    const Eigen::Vector2d j1 = BaseToMap(base, {k.geometry().j1[0], 0, 0}).head<2>();
    std::optional<PlacePlan> place;
    Eigen::Vector2d spot = Eigen::Vector2d::Zero();
    // The nearest free spot may be out of reach: try the free spots by distance.
    for (int attempt = 0; attempt < 12 && !place; ++attempt) {
      const auto s = ChoosePlacementSpot(kTable, avoid, j1);
      if (!s) break;
      const PlacePlan p = object.posture == perception::ObjectPosture::kLying
                              ? PlanStandUp(g, *s, base, kTable, planner, Arm())
                              : PlanPlace(g, *s, base, kTable, planner, Arm());
      if (p.ok) {
        place = p;
        spot = *s;
      } else {
        avoid.push_back(*s);
        out.reason = p.reason;
      }
    }
    out.place_planned = place.has_value();
    if (!place) return out;
    const MotionResult to_above = planner.JointMove(Arm(), place->q_above, world, g.held);
    EXPECT_TRUE(to_above.ok) << to_above.error;
    Execute(to_above.trajectory, 0.5);
    Execute(place->lowering, 0.5);
    SetFingers(0.04);
    Run(1.0);
    Execute(place->retreating, 0.3);
    const MotionResult home = planner.JointMove(Arm(), {Arm()[0], 0, 0, 0, 0}, world);
    EXPECT_TRUE(home.ok) << home.error;
    Execute(home.trajectory, 0.5);
    const Eigen::Vector3d end = BodyPos(body);
    out.tilt_after = Tilt(body);
    out.z_after = end.z();
    out.spot_error = (end.head<2>() - spot).norm();
    others->push_back(end.head<2>());
    return out;
  }

  static void Print(const char* name, const Outcome& o) {
    std::printf("[%s] held %d (gap %.1f mm), lifted %.1f mm, tilt after %.2f deg, z %.4f m, %.1f mm from the spot%s%s\n",
                name, o.held, o.gap * 1e3, o.lifted * 1e3, o.tilt_after * 180 / kPi, o.z_after, o.spot_error * 1e3,
                o.reason.empty() ? "" : ": ", o.reason.c_str());
  }

  mjModel* model_ = nullptr;
  mjData* data_ = nullptr;
  std::array<int, 5> arm_act_{}, arm_qpos_{};
  std::array<int, 2> finger_act_{}, finger_qpos_{};
};

TEST_F(ManipulationPhysicsTest, PlannedGraspsMoveACubeAndACylinderToFreeSpotsStanding) {
  const int cube = mj_name2id(model_, mjOBJ_BODY, "cube");
  const int cylinder = mj_name2id(model_, mjOBJ_BODY, "cylinder");
  ASSERT_GE(cube, 0);
  ASSERT_GE(cylinder, 0);
  Run(0.5);  // let the objects settle
  std::vector<Eigen::Vector2d> others = {BodyPos(cylinder).head<2>()};
  const Outcome c = PickAndPlace(cube, 0.05, perception::ObjectShape::kBox, &others);
  Print("cube", c);
  others.front() = others.back();  // the cube's new place
  others.pop_back();
  others.push_back(BodyPos(cylinder).head<2>());
  const Outcome y = PickAndPlace(cylinder, 0.10, perception::ObjectShape::kCylinder, &others);
  Print("cylinder", y);
  std::printf("sim time %.1f s\n", data_->time);
  for (const Outcome* o : {&c, &y}) {
    EXPECT_TRUE(o->grasp_planned) << o->reason;
    EXPECT_TRUE(o->held) << "gap " << o->gap;
    EXPECT_GT(o->lifted, 0.09);
    EXPECT_TRUE(o->place_planned) << o->reason;
    EXPECT_LT(o->tilt_after, 10 * kPi / 180);
    EXPECT_GT(o->z_after, kTable.height);
    EXPECT_LT(o->spot_error, 0.02);
  }
}

// A cylinder lying on the table is picked across its axis and set down standing: the arm
// leans back over its own axis for the upright placement (PlanStandUp), so the wrist's half
// turn from the grasp's roll stays within j5's range.
TEST_F(ManipulationPhysicsTest, StandsALyingCylinderUp) {
  const int cylinder = mj_name2id(model_, mjOBJ_BODY, "cylinder");
  const int cube = mj_name2id(model_, mjOBJ_BODY, "cube");
  ASSERT_GE(cylinder, 0);
  const double axis_yaw = 0.63;
  const Eigen::Vector2d xy(-0.33, -0.08);
  const int q = Qpos("cylinder");
  // Body z (the cylinder's axis) turned down onto the table along axis_yaw.
  const Eigen::Quaterniond lying(Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d(-std::sin(axis_yaw), std::cos(axis_yaw), 0)));
  const double pose[7] = {xy.x(), xy.y(), kTable.height + 0.025, lying.w(), lying.x(), lying.y(), lying.z()};
  std::copy(pose, pose + 7, data_->qpos + q);
  mj_forward(model_, data_);
  Run(0.5);
  ASSERT_GT(Tilt(cylinder), 80 * kPi / 180);
  perception::ObjectEstimate o;
  o.center = BodyPos(cylinder);
  o.height = 0.05;
  o.length = 0.10;
  const double* m = data_->xmat + 9 * cylinder;
  o.axis = Eigen::Vector3d(m[2], m[5], 0.0).normalized();
  o.yaw = std::atan2(o.axis.y(), o.axis.x());
  o.shape = perception::ObjectShape::kCylinder;
  o.posture = perception::ObjectPosture::kLying;
  std::vector<Eigen::Vector2d> others = {BodyPos(cube).head<2>()};
  const Outcome y = PickAndPlace(cylinder, o, &others);
  Print("lying cylinder", y);
  EXPECT_TRUE(y.grasp_planned) << y.reason;
  EXPECT_TRUE(y.held) << "gap " << y.gap;
  EXPECT_GT(y.lifted, 0.09);
  EXPECT_TRUE(y.place_planned) << y.reason;
  // Either end down: the axis within 10 deg of vertical.
  EXPECT_LT(std::min(y.tilt_after, kPi - y.tilt_after), 10 * kPi / 180);
  EXPECT_NEAR(y.z_after, kTable.height + 0.05, 0.01);
  EXPECT_LT(y.spot_error, 0.02);
}

TEST_F(ManipulationPhysicsTest, ClosingOnNothingIsNotAHold) {
  const ArmKinematics k;
  const ArmMotionPlanner planner(k);
  // An estimate where there is no object: the fingers close to the end of their stroke.
  perception::ObjectEstimate ghost;
  ghost.center = {0.30 * std::cos(2.3), 0.30 * std::sin(2.3), kTable.height + 0.03};
  ghost.height = ghost.length = 0.06;
  ghost.shape = perception::ObjectShape::kCylinder;
  const Eigen::Vector3d base = DockPose(kTable, DockBearing(kTable, ghost));
  PlaceBase(base);
  const GraspPlan g = PlanGrasp(ghost, base, kTable, planner, Arm());
  ASSERT_TRUE(g.ok) << g.reason;
  ArmWorld world;
  world.robot = RobotBody();
  SetFingers(0.04);
  Execute(planner.JointMove(Arm(), g.q_pre, world).trajectory, 0.5);
  Execute(g.approach, 0.3);
  SetFingers(0.0);
  Run(1.0);
  std::printf("gap closed on nothing: %.1f mm\n", Gap() * 1e3);
  EXPECT_FALSE(IsHeld(Gap(), g));
}

}  // namespace
}  // namespace youbot::autonomy::manipulation
