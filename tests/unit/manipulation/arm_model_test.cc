// Forward kinematics against the MJCF model: for random joint vectors, the grasp_center
// site and the joint bodies placed by MuJoCo's mj_kinematics match ArmKinematics.
#include <mujoco/mujoco.h>

#include <random>
#include <string>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include "server/autonomy/manipulation/arm_kinematics.h"

#ifndef YOUBOT_SOURCE_DIR
#error "YOUBOT_SOURCE_DIR must point at the repository root"
#endif

namespace youbot::autonomy::manipulation {
namespace {

class ArmModelTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string path = std::string(YOUBOT_SOURCE_DIR) + "/sim/models/youbot.xml";
    char error[1000] = "";
    model_ = mj_loadXML(path.c_str(), nullptr, error, sizeof(error));
    ASSERT_NE(model_, nullptr) << path << ": " << error;
    data_ = mj_makeData(model_);
  }
  void TearDown() override {
    if (data_) mj_deleteData(data_);
    if (model_) mj_deleteModel(model_);
  }
  int Qpos(const char* joint) const { return model_->jnt_qposadr[mj_name2id(model_, mjOBJ_JOINT, joint)]; }
  Eigen::Vector3d Body(const char* name) const {
    const int id = mj_name2id(model_, mjOBJ_BODY, name);
    EXPECT_GE(id, 0) << name;
    return Eigen::Map<const Eigen::Vector3d>(data_->xpos + 3 * std::max(id, 0));
  }

  mjModel* model_ = nullptr;
  mjData* data_ = nullptr;
};

TEST_F(ArmModelTest, JointLimitsMatchTheModel) {
  const ArmGeometry g;
  const char* joints[5] = {"arm_j1", "arm_j2", "arm_j3", "arm_j4", "arm_j5"};
  for (int i = 0; i < 5; ++i) {
    const int id = mj_name2id(model_, mjOBJ_JOINT, joints[i]);
    ASSERT_GE(id, 0);
    EXPECT_NEAR(model_->jnt_range[2 * id], g.lower[i], 1e-6) << joints[i];
    EXPECT_NEAR(model_->jnt_range[2 * id + 1], g.upper[i], 1e-6) << joints[i];
  }
}

TEST_F(ArmModelTest, ForwardKinematicsMatchesMujocoWithinAMillimetre) {
  const ArmKinematics k;
  const int site = mj_name2id(model_, mjOBJ_SITE, "grasp_center");
  ASSERT_GE(site, 0);
  const char* joints[5] = {"arm_j1", "arm_j2", "arm_j3", "arm_j4", "arm_j5"};
  std::mt19937 rng(11);
  double worst = 0, worst_rotation = 0;
  for (int n = 0; n < 500; ++n) {
    JointVector q;
    for (int i = 0; i < 5; ++i) {
      q[i] = std::uniform_real_distribution<double>(k.geometry().lower[i], k.geometry().upper[i])(rng);
      data_->qpos[Qpos(joints[i])] = q[i];
    }
    mj_kinematics(model_, data_);
    const ArmFrames f = k.Frames(q);
    const Eigen::Vector3d site_pos = Eigen::Map<const Eigen::Vector3d>(data_->site_xpos + 3 * site);
    const Eigen::Matrix3d site_rot = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(
        data_->site_xmat + 9 * site);
    worst = std::max(worst, (site_pos - f.grasp.translation()).norm());
    worst_rotation = std::max(worst_rotation, (site_rot - f.grasp.linear()).norm());
    EXPECT_LT((Body("arm_link_2") - f.j2.translation()).norm(), 1e-3);
    EXPECT_LT((Body("arm_link_3") - f.j3.translation()).norm(), 1e-3);
    EXPECT_LT((Body("arm_link_4") - f.j4.translation()).norm(), 1e-3);
    EXPECT_LT((Body("gripper_palm") - f.j5.translation()).norm(), 1e-3);
  }
  std::printf("grasp_center: worst position error %.3g m, rotation error %.3g over 500 joint vectors\n", worst,
              worst_rotation);
  EXPECT_LT(worst, 1e-3);
  EXPECT_LT(worst_rotation, 1e-3);
}

}  // namespace
}  // namespace youbot::autonomy::manipulation
