// Physics proof for the youBot model: the gripper holds a 50 mm cube and a 50 mm cylinder by
// friction alone (no weld, equality or attachment), with the contact settings of
// sim/models/physics_options.xml and the finger pads of sim/models/youbot.xml.
//
// Joint commands are scripted from the true object pose (ground truth is fine in this test
// only). For each object: place the base at the table, open, come down from above with the
// gripper pitched, close (force-limited), lift 10 cm, hold 10 s, check the slip of the object
// relative to the grasp_center site, put it down, release, back off, and check that it stands
// on the table.
#include <mujoco/mujoco.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <gtest/gtest.h>

#ifndef YOUBOT_SOURCE_DIR
#error "YOUBOT_SOURCE_DIR must point at the repository root"
#endif

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTableHeight = 0.185;
constexpr double kTableRadius = 0.40;

using Joints = std::array<double, 5>;

// Analytic IK for the arm. Frames follow sim/models/README.md: base frame on the floor under
// the base centre; j1 axis at (0.167, 0, *); j2 pivot 0.033 further out along the arm
// direction and 0.245 above the floor; j2, j3, j4 pitch about the same horizontal axis, so
// the arm is a planar 3R chain in the vertical plane through the j1 axis. Pitch joints are 0
// with the arm straight up and positive when leaning forward.
struct ArmIk {
  static constexpr double kJ1X = 0.167;         // j1 axis, base frame x
  static constexpr double kJ2R = 0.033;         // j2 pivot, radial offset from the j1 axis
  static constexpr double kJ2Z = 0.245;         // j2 pivot height above the floor
  static constexpr double kL2 = 0.155;          // j2 -> j3
  static constexpr double kL3 = 0.135;          // j3 -> j4
  static constexpr double kL4 = 0.130 + 0.0575; // j4 -> grasp_center along the gripper axis
  static constexpr double kL4x = -0.002;        // j4 -> j5 offset along link x
  static constexpr std::array<double, 5> kLo = {-2.94961, -1.13446, -2.54818, -1.78896,
                                                -2.92343};
  static constexpr std::array<double, 5> kHi = {2.94961, 1.5708, 2.63545, 1.78896, 2.92343};

  // p: grasp_center target in the base frame. pitch: angle of the gripper axis from straight
  // up (pi points it down, pi/2 straight forward). roll: j5. Elbow-up solution. Returns false
  // when out of reach or beyond a joint limit.
  static bool Solve(const Eigen::Vector3d& p, double pitch, double roll, Joints* q) {
    const double q1 = std::atan2(p.y(), p.x() - kJ1X);
    const double r = std::hypot(p.x() - kJ1X, p.y()) - kJ2R;
    const double z = p.z() - kJ2Z;
    // Wrist (j4) position in the arm plane: grasp point minus the gripper's length.
    const double wr = r - kL4 * std::sin(pitch) - kL4x * std::cos(pitch);
    const double wz = z - kL4 * std::cos(pitch) + kL4x * std::sin(pitch);
    const double c3 = (wr * wr + wz * wz - kL2 * kL2 - kL3 * kL3) / (2 * kL2 * kL3);
    if (c3 > 1.0 || c3 < -1.0) return false;
    const double q3 = std::acos(c3);
    const double q2 = std::atan2(wr, wz) - std::atan2(kL3 * std::sin(q3), kL2 + kL3 * std::cos(q3));
    const double q4 = pitch - q2 - q3;
    *q = {q1, q2, q3, q4, roll};
    for (int i = 0; i < 5; ++i) {
      if ((*q)[i] < kLo[i] || (*q)[i] > kHi[i]) return false;
    }
    return true;
  }
};

double SmoothStep(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * (3 - 2 * s);
}

struct GraspFigures {
  double pitch = 0;             // rad, gripper pitch used
  double lift_slip = 0;         // m, object offset change from closed to lifted
  double hold_slip = 0;         // m, change over the 10 s hold
  double hold_slip_max = 0;     // m, largest change at any time in the hold
  double carry_slip = 0;        // m, change over a drive away and back at top speed
  double squeeze = 0;           // N, finger actuator force at the end of the hold
  double opening_held = 0;      // m, between the pads while holding
  double lifted_height = 0;     // m, object rise at the end of the lift
  double tilt_after = 0;        // rad, object tilt after release
  double z_after = 0;           // m, object centre height after release
  double radial_after = 0;      // m, object distance from the table centre after release
  double placement_error = 0;   // m, horizontal distance from the place target
};

class GraspPhysicsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string path = std::string(YOUBOT_SOURCE_DIR) + "/sim/models/grasp_test_scene.xml";
    char error[1000] = "";
    model_ = mj_loadXML(path.c_str(), nullptr, error, sizeof(error));
    ASSERT_NE(model_, nullptr) << path << ": " << error;
    data_ = mj_makeData(model_);
    grasp_site_ = mj_name2id(model_, mjOBJ_SITE, "grasp_center");
    ASSERT_GE(grasp_site_, 0);
    const char* arm[5] = {"arm_j1", "arm_j2", "arm_j3", "arm_j4", "arm_j5"};
    for (int i = 0; i < 5; ++i) {
      arm_act_[i] = Actuator(arm[i]);
      arm_qpos_[i] = QposAdr(arm[i]);
    }
    finger_act_[0] = Actuator("finger_left");
    finger_act_[1] = Actuator("finger_right");
    finger_qpos_[0] = QposAdr("finger_left");
    finger_qpos_[1] = QposAdr("finger_right");
    mj_forward(model_, data_);
  }

  void TearDown() override {
    if (data_) mj_deleteData(data_);
    if (model_) mj_deleteModel(model_);
  }

  int Actuator(const char* name) {
    const int id = mj_name2id(model_, mjOBJ_ACTUATOR, name);
    EXPECT_GE(id, 0) << "actuator " << name;
    return id;
  }
  int QposAdr(const char* joint) {
    const int id = mj_name2id(model_, mjOBJ_JOINT, joint);
    EXPECT_GE(id, 0) << "joint " << joint;
    return id < 0 ? 0 : model_->jnt_qposadr[id];
  }

  // Teleports the base (its joints are the planar pose) and holds it with zero velocity.
  void PlaceBase(double x, double y, double yaw) {
    data_->qpos[QposAdr("base_x")] = x;
    data_->qpos[QposAdr("base_y")] = y;
    data_->qpos[QposAdr("base_yaw")] = yaw;
    for (const char* j : {"base_x", "base_y", "base_yaw"}) {
      data_->qvel[model_->jnt_dofadr[mj_name2id(model_, mjOBJ_JOINT, j)]] = 0;
    }
    for (const char* a : {"base_vx", "base_vy", "base_vyaw"}) data_->ctrl[Actuator(a)] = 0;
    base_ = {x, y, yaw};
    mj_forward(model_, data_);
  }

  Eigen::Vector3d WorldToBase(const Eigen::Vector3d& w) const {
    const double c = std::cos(base_[2]), s = std::sin(base_[2]);
    const double dx = w.x() - base_[0], dy = w.y() - base_[1];
    return {c * dx + s * dy, -s * dx + c * dy, w.z()};
  }

  Eigen::Vector3d BodyPos(int body) const {
    return Eigen::Map<const Eigen::Vector3d>(data_->xpos + 3 * body);
  }
  Eigen::Matrix3d BodyRot(int body) const {
    return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(data_->xmat + 9 * body);
  }
  Eigen::Vector3d SitePos() const {
    return Eigen::Map<const Eigen::Vector3d>(data_->site_xpos + 3 * grasp_site_);
  }
  Eigen::Matrix3d SiteRot() const {
    return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(data_->site_xmat +
                                                                          9 * grasp_site_);
  }
  // The object's centre in the grasp_center site frame.
  Eigen::Vector3d InGrip(int body) const {
    return SiteRot().transpose() * (BodyPos(body) - SitePos());
  }
  double Tilt(int body) const { return std::acos(std::clamp(BodyRot(body)(2, 2), -1.0, 1.0)); }

  void SetArm(const Joints& q) {
    for (int i = 0; i < 5; ++i) data_->ctrl[arm_act_[i]] = q[i];
  }
  Joints ArmNow() const {
    Joints q;
    for (int i = 0; i < 5; ++i) q[i] = data_->qpos[arm_qpos_[i]];
    return q;
  }
  void SetFingers(double each) {
    data_->ctrl[finger_act_[0]] = each;
    data_->ctrl[finger_act_[1]] = each;
  }

  // Steps physics for `seconds`, calling `each(s)` with s in [0, 1] before every step.
  void Run(double seconds, const std::function<void(double)>& each = nullptr) {
    const int steps = static_cast<int>(std::lround(seconds / model_->opt.timestep));
    for (int i = 0; i < steps; ++i) {
      if (each) each(static_cast<double>(i + 1) / steps);
      mj_step(model_, data_);
      ASSERT_FALSE(HasDiverged()) << "physics diverged at t=" << data_->time;
    }
  }
  bool HasDiverged() const {
    for (int i = 0; i < model_->nq; ++i) {
      if (!std::isfinite(data_->qpos[i])) return true;
    }
    return data_->warning[mjWARN_BADQACC].number > 0;
  }

  // Joint-space move to q over `seconds`.
  void MoveJoints(const Joints& q, double seconds) {
    const Joints from = ArmNow();
    Run(seconds, [&](double s) {
      const double a = SmoothStep(s);
      Joints t;
      for (int i = 0; i < 5; ++i) t[i] = from[i] + a * (q[i] - from[i]);
      SetArm(t);
    });
  }
  // Straight-line move of the grasp_center target (base frame), constant pitch and roll.
  void MoveLine(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double pitch, double roll,
                double seconds) {
    Run(seconds, [&](double s) {
      Joints q;
      const Eigen::Vector3d p = from + SmoothStep(s) * (to - from);
      ASSERT_TRUE(ArmIk::Solve(p, pitch, roll, &q)) << "unreachable " << p.transpose();
      SetArm(q);
    });
  }

  // Drives the base `distance` forward (m) or turns it `angle` (rad) with a sine velocity
  // profile peaking at the base's top speed (0.8 m/s, 1.5 rad/s), base-frame commands rotated
  // into the world frame as the World does.
  void Drive(double distance, double angle) {
    const double peak = distance != 0 ? 0.8 : 1.5;
    const double amount = distance != 0 ? distance : angle;
    const double duration = kPi * std::fabs(amount) / (2 * peak);
    const int vx = Actuator("base_vx"), vy = Actuator("base_vy"), vyaw = Actuator("base_vyaw");
    const int yaw = QposAdr("base_yaw");
    Run(duration, [&](double s) {
      const double v = std::copysign(peak, amount) * std::sin(kPi * s);
      const double forward = distance != 0 ? v : 0.0;
      const double c = std::cos(data_->qpos[yaw]), n = std::sin(data_->qpos[yaw]);
      data_->ctrl[vx] = c * forward;
      data_->ctrl[vy] = n * forward;
      data_->ctrl[vyaw] = distance != 0 ? 0.0 : v;
    });
    data_->ctrl[vx] = data_->ctrl[vy] = data_->ctrl[vyaw] = 0;
    Run(0.3);
  }

  // Picks the free body `object` (standing on the table), lifts it, holds it, and puts it
  // down `place_shift` (world, horizontal) from where it was.
  GraspFigures PickHoldPlace(const char* object, double grip_height, double pitch,
                             const Eigen::Vector3d& place_shift) {
    GraspFigures f;
    f.pitch = pitch;
    const int body = mj_name2id(model_, mjOBJ_BODY, object);
    EXPECT_GE(body, 0) << object;
    if (body < 0) return f;
    const Eigen::Vector3d start = BodyPos(body);
    // Base square to the table, the object on the arm's centre line, 0.395 m ahead of the
    // base centre (the front of the base is then 3 cm from the table edge).
    PlaceBase(start.x() - 0.395, start.y(), 0.0);
    const Eigen::Vector3d grasp = WorldToBase(
        {start.x(), start.y(), kTableHeight + grip_height});
    const Eigen::Vector3d above = grasp + Eigen::Vector3d(0, 0, 0.08);
    const Eigen::Vector3d lifted = grasp + Eigen::Vector3d(0, 0, 0.10);

    Joints q_above;
    EXPECT_TRUE(ArmIk::Solve(above, pitch, 0.0, &q_above));
    SetFingers(0.04);
    MoveJoints(q_above, 2.5);
    Run(0.5);
    MoveLine(above, grasp, pitch, 0.0, 1.5);
    Run(0.5);
    SetFingers(0.0);  // close: the force limit sets the squeeze
    Run(1.0);
    const Eigen::Vector3d closed = InGrip(body);
    const double z_closed = BodyPos(body).z();
    MoveLine(grasp, lifted, pitch, 0.0, 2.0);
    Run(0.5);
    const Eigen::Vector3d held = InGrip(body);
    f.lift_slip = (held - closed).norm();
    f.lifted_height = BodyPos(body).z() - z_closed;
    int tick = 0;
    Run(10.0, [&](double) {
      f.hold_slip_max = std::max(f.hold_slip_max, (InGrip(body) - held).norm());
      if (trace_ && tick++ % 250 == 0) Trace(body, held);
    });
    f.hold_slip = (InGrip(body) - held).norm();
    f.squeeze = 0.5 * (std::fabs(data_->actuator_force[finger_act_[0]]) +
                       std::fabs(data_->actuator_force[finger_act_[1]]));
    f.opening_held = data_->qpos[finger_qpos_[0]] + data_->qpos[finger_qpos_[1]] + 0.002;
    // Carry: back away 0.4 m at up to 0.8 m/s, turn 0.6 rad and back, drive back in.
    for (const auto& [d, a] : {std::pair{-0.4, 0.0}, {0.0, 0.6}, {0.0, -0.6}, {0.4, 0.0}}) {
      Drive(d, a);
      if (trace_) Trace(body, held);
    }
    Run(0.5);
    f.carry_slip = (InGrip(body) - held).norm();
    // The base is back within a few mm; aim the place spot from where it really is (the arm
    // targets are in the base frame, so `lifted` still holds).
    base_ = {data_->qpos[QposAdr("base_x")], data_->qpos[QposAdr("base_y")],
             data_->qpos[QposAdr("base_yaw")]};
    const Eigen::Vector3d place = WorldToBase(
        {start.x() + place_shift.x(), start.y() + place_shift.y(), kTableHeight + grip_height + 0.002});
    const Eigen::Vector3d place_above = place + Eigen::Vector3d(0, 0, 0.08);
    const Eigen::Vector3d place_lifted = place + Eigen::Vector3d(0, 0, 0.098);
    // Carry to the place spot above the table, lower, release, back off.
    MoveLine(lifted, place_lifted, pitch, 0.0, 1.5);
    MoveLine(place_lifted, place, pitch, 0.0, 2.0);
    Run(0.5);
    SetFingers(0.04);
    Run(1.0);
    MoveLine(place, place_above, pitch, 0.0, 1.5);
    MoveJoints({0, 0, 0, 0, 0}, 2.0);  // back to the upright pose, clear of the table
    Run(0.5);
    const Eigen::Vector3d end = BodyPos(body);
    f.tilt_after = Tilt(body);
    f.z_after = end.z();
    f.radial_after = std::hypot(end.x(), end.y());
    f.placement_error = std::hypot(end.x() - start.x() - place_shift.x(),
                                   end.y() - start.y() - place_shift.y());
    return f;
  }

  // Prints the object's offset in the grip and its contacts with the robot (when
  // YOUBOT_GRASP_TRACE is set).
  void Trace(int body, const Eigen::Vector3d& ref) const {
    const Eigen::Vector3d g = InGrip(body);
    std::printf("t %.2f grip offset %+.2f %+.2f %+.2f mm tilt %.2f deg |", data_->time,
                (g - ref).x() * 1e3, (g - ref).y() * 1e3, (g - ref).z() * 1e3,
                Tilt(body) * 180 / kPi);
    for (int i = 0; i < data_->ncon; ++i) {
      const mjContact& c = data_->contact[i];
      const int b1 = model_->geom_bodyid[c.geom1], b2 = model_->geom_bodyid[c.geom2];
      if (b1 != body && b2 != body) continue;
      mjtNum force[6];
      mj_contactForce(model_, data_, i, force);
      std::printf(" [%s d=%.2fmm fn=%.1f ft=%.2f,%.2f tq=%.4f]",
                  mj_id2name(model_, mjOBJ_GEOM, b1 == body ? c.geom2 : c.geom1), c.dist * 1e3,
                  force[0], force[1], force[2], c.dim > 3 ? force[3] : 0.0);
    }
    std::printf("\n");
  }

  static void Print(const char* name, const GraspFigures& f) {
    std::printf(
        "[%s] pitch %.1f deg | lift slip %.2f mm | hold slip %.3f mm (max %.3f) over 10 s | "
        "carry slip %.2f mm | squeeze %.1f N | opening %.1f mm | lifted %.1f mm | after release: tilt %.2f deg, "
        "z %.4f m, %.3f m from table centre, %.1f mm from target\n",
        name, f.pitch * 180 / kPi, f.lift_slip * 1e3, f.hold_slip * 1e3, f.hold_slip_max * 1e3,
        f.carry_slip * 1e3, f.squeeze, f.opening_held * 1e3, f.lifted_height * 1e3, f.tilt_after * 180 / kPi,
        f.z_after, f.radial_after, f.placement_error * 1e3);
  }

  mjModel* model_ = nullptr;
  mjData* data_ = nullptr;
  int grasp_site_ = -1;
  std::array<int, 5> arm_act_{};
  std::array<int, 5> arm_qpos_{};
  std::array<int, 2> finger_act_{};
  std::array<int, 2> finger_qpos_{};
  std::array<double, 3> base_{};
  bool trace_ = std::getenv("YOUBOT_GRASP_TRACE") != nullptr;
};

TEST_F(GraspPhysicsTest, ModelHasTheContractNamesAndNoConstraints) {
  for (const char* b : {"base", "wheel_fl", "wheel_fr", "wheel_rl", "wheel_rr", "gripper_palm",
                        "casing"}) {
    EXPECT_GE(mj_name2id(model_, mjOBJ_BODY, b), 0) << "body " << b;
  }
  for (const char* j : {"base_x", "base_y", "base_yaw", "wheel_fl", "wheel_fr", "wheel_rl",
                        "wheel_rr", "arm_j1", "arm_j2", "arm_j3", "arm_j4", "arm_j5",
                        "finger_left", "finger_right", "casing_pan"}) {
    EXPECT_GE(mj_name2id(model_, mjOBJ_JOINT, j), 0) << "joint " << j;
  }
  for (const char* a : {"base_vx", "base_vy", "base_vyaw", "arm_j1", "arm_j2", "arm_j3",
                        "arm_j4", "arm_j5", "finger_left", "finger_right", "casing_pan"}) {
    EXPECT_GE(mj_name2id(model_, mjOBJ_ACTUATOR, a), 0) << "actuator " << a;
  }
  for (const char* s : {"base_frame", "grasp_center", "depth_camera", "lidar"}) {
    EXPECT_GE(mj_name2id(model_, mjOBJ_SITE, s), 0) << "site " << s;
  }
  EXPECT_EQ(model_->neq, 0) << "grasping must not rely on equality constraints";
  // Every robot geom is in group 1.
  const int base = mj_name2id(model_, mjOBJ_BODY, "base");
  for (int g = 0; g < model_->ngeom; ++g) {
    if (model_->body_rootid[model_->geom_bodyid[g]] == base) {
      EXPECT_EQ(model_->geom_group[g], 1) << mj_id2name(model_, mjOBJ_GEOM, g);
    }
  }
  // The fully open gripper leaves at least 70 mm between the pads.
  data_->qpos[finger_qpos_[0]] = 0.04;
  data_->qpos[finger_qpos_[1]] = 0.04;
  mj_kinematics(model_, data_);
  const int l = mj_name2id(model_, mjOBJ_GEOM, "finger_left_pad");
  const int r = mj_name2id(model_, mjOBJ_GEOM, "finger_right_pad");
  ASSERT_GE(l, 0);
  ASSERT_GE(r, 0);
  const double gap = (Eigen::Map<Eigen::Vector3d>(data_->geom_xpos + 3 * l) -
                      Eigen::Map<Eigen::Vector3d>(data_->geom_xpos + 3 * r)).norm() -
                     model_->geom_size[3 * l + 1] - model_->geom_size[3 * r + 1];
  EXPECT_GE(gap, 0.070);
}

TEST_F(GraspPhysicsTest, IkMatchesForwardKinematics) {
  PlaceBase(0, 0, 0);
  int checked = 0;
  for (double x : {0.33, 0.40, 0.48, 0.55}) {
    for (double y : {-0.1, 0.0, 0.12}) {
      for (double z : {0.20, 0.26, 0.33}) {
        for (double pitch : {1.6, 2.2, 2.6}) {
          Joints q;
          if (!ArmIk::Solve({x, y, z}, pitch, 0.4, &q)) continue;
          for (int i = 0; i < 5; ++i) data_->qpos[arm_qpos_[i]] = q[i];
          mj_kinematics(model_, data_);
          EXPECT_LT((SitePos() - Eigen::Vector3d(x, y, z)).norm(), 1e-9);
          // The gripper axis (site z) has the requested pitch.
          EXPECT_NEAR(std::acos(std::clamp(SiteRot()(2, 2), -1.0, 1.0)), pitch, 1e-9);
          ++checked;
        }
      }
    }
  }
  EXPECT_GT(checked, 20);
}

TEST_F(GraspPhysicsTest, PicksCubeThenCylinderByFrictionAndPutsThemBackStanding) {
  const auto wall_start = std::chrono::steady_clock::now();
  const int cube = mj_name2id(model_, mjOBJ_BODY, "cube");
  const int cylinder = mj_name2id(model_, mjOBJ_BODY, "cylinder");
  ASSERT_GE(cube, 0);
  ASSERT_GE(cylinder, 0);
  Run(0.5);  // let the objects settle on the table

  // Grip 8 mm below the top so the pitched palm clears the object.
  const GraspFigures c = PickHoldPlace("cube", 0.042, 140 * kPi / 180, {0.0, 0.03, 0.0});
  Print("cube", c);
  const GraspFigures y = PickHoldPlace("cylinder", 0.092, 130 * kPi / 180, {0.0, -0.03, 0.0});
  Print("cylinder", y);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  std::printf("sim time %.1f s, wall %.2f s (%.0fx real time)\n", data_->time, wall,
              data_->time / wall);

  for (const GraspFigures* f : {&c, &y}) {
    EXPECT_GT(f->lifted_height, 0.095);     // really lifted 10 cm
    EXPECT_LT(f->lift_slip, 0.005);
    EXPECT_LT(f->hold_slip, 0.005);         // the brief's bar: < 5 mm over 10 s
    EXPECT_LT(f->hold_slip_max, 0.005);
    EXPECT_LT(f->carry_slip, 0.005);
    EXPECT_LT(f->tilt_after, 10 * kPi / 180);
    EXPECT_GT(f->z_after, kTableHeight);    // on the table, not the floor
    EXPECT_LT(f->radial_after, kTableRadius);
    EXPECT_LT(f->placement_error, 0.02);
  }
}

}  // namespace
