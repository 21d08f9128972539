// Analytic IK of the youBot arm: round trips over the workspace, joint limits, unreachable
// targets, branch choice, roll for a closing direction.
#include "server/autonomy/manipulation/arm_kinematics.h"

#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

namespace youbot::autonomy::manipulation {
namespace {

constexpr double kPi = std::numbers::pi;

JointVector RandomJoints(const ArmGeometry& g, std::mt19937& rng) {
  JointVector q;
  for (int i = 0; i < 5; ++i) q[i] = std::uniform_real_distribution<double>(g.lower[i], g.upper[i])(rng);
  return q;
}

double JointDistance(const JointVector& a, const JointVector& b) {
  double d = 0;
  for (int i = 0; i < 5; ++i) d = std::max(d, std::fabs(a[i] - b[i]));
  return d;
}

// Position error and orientation error (Frobenius norm of the rotation difference).
void ExpectSameFrame(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double tolerance) {
  EXPECT_LT((a.translation() - b.translation()).norm(), tolerance);
  EXPECT_LT((a.linear() - b.linear()).norm(), tolerance);
}

TEST(ArmKinematics, ForwardOfTheZeroPoseIsStraightUp) {
  const ArmKinematics k;
  const GripperPose p = k.Forward({0, 0, 0, 0, 0});
  // j1 (0.167, 0, 0.226) + j2 (0.033, 0, 0.019) + 0.155 + 0.135 + (-0.002, 0.130) + 0.0575.
  EXPECT_NEAR(p.position.x(), 0.198, 1e-12);
  EXPECT_NEAR(p.position.y(), 0.0, 1e-12);
  EXPECT_NEAR(p.position.z(), 0.245 + 0.155 + 0.135 + 0.130 + 0.0575, 1e-12);
  EXPECT_NEAR(p.pitch, 0.0, 1e-12);
  EXPECT_NEAR(p.roll, 0.0, 1e-12);
}

TEST(ArmKinematics, RandomJointVectorsRoundTrip) {
  const ArmKinematics k;
  std::mt19937 rng(7);
  int flipped = 0, elbow_down = 0;
  for (int n = 0; n < 2000; ++n) {
    const JointVector q = RandomJoints(k.geometry(), rng);
    const Eigen::Isometry3d frame = k.GraspFrame(q);
    const GripperPose pose = k.Forward(q);
    ExpectSameFrame(k.PoseToFrame(pose), frame, 1e-9);
    const std::vector<IkSolution> all = k.AllSolutions(pose);
    ASSERT_FALSE(all.empty());
    // The original configuration is among the solutions...
    double nearest = 1e9;
    for (const IkSolution& s : all) {
      nearest = std::min(nearest, JointDistance(s.q, q));
      // ...and every solution reaches the same pose.
      ExpectSameFrame(k.GraspFrame(s.q), frame, 1e-6);
    }
    EXPECT_LT(nearest, 1e-6) << "sample " << n;
    const IkResult r = k.Solve(pose, q);
    ASSERT_EQ(r.status, IkStatus::kOk);
    EXPECT_LT(JointDistance(r.best.q, q), 1e-6) << "seeded with the original, IK returns it";
    flipped += r.best.flipped;
    elbow_down += !r.best.elbow_up;
  }
  // The random sample covers every branch.
  EXPECT_GT(flipped, 100);
  EXPECT_GT(elbow_down, 100);
}

TEST(ArmKinematics, CartesianWorkspaceRoundTripWithinLimits) {
  const ArmKinematics k;
  IkOptions options;
  options.limit_margin = 0.01;
  int solved = 0, tried = 0;
  for (double x = -0.2; x <= 0.75; x += 0.05) {
    for (double y = -0.5; y <= 0.5; y += 0.05) {
      for (double z = 0.0; z <= 0.8; z += 0.05) {
        for (double pitch : {0.0, 0.8, kPi / 2, 2.2, 2.6, kPi}) {
          ++tried;
          const GripperPose target{{x, y, z}, pitch, 0.3};
          const IkResult r = k.Solve(target, std::nullopt, options);
          if (r.status != IkStatus::kOk) continue;
          ++solved;
          for (const IkSolution& s : r.solutions) {
            EXPECT_TRUE(k.WithinLimits(s.q, options.limit_margin));
            const Eigen::Isometry3d reached = k.GraspFrame(s.q);
            ASSERT_LT((reached.translation() - target.position).norm(), 1e-6);
            ExpectSameFrame(reached, k.PoseToFrame(target), 1e-6);
          }
        }
      }
    }
  }
  EXPECT_GT(solved, 2000) << "of " << tried;
}

TEST(ArmKinematics, TableTopGraspsAheadAndToTheSideAreReachable) {
  const ArmKinematics k;
  // Grasp centres 4 cm above a 0.185 m table top, gripper pitched 130..180 deg.
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0.395, 0.0, 0.227), Eigen::Vector3d(0.167, 0.33, 0.227),
                                  Eigen::Vector3d(0.167, -0.33, 0.227), Eigen::Vector3d(0.50, 0.1, 0.227)}) {
    bool any = false;
    for (double pitch = 130 * kPi / 180; pitch <= kPi + 1e-9; pitch += 5 * kPi / 180) {
      any = any || k.Solve({p, pitch, 0.0}).status == IkStatus::kOk;
    }
    EXPECT_TRUE(any) << p.transpose();
  }
}

TEST(ArmKinematics, UnreachableTargetsAreReportedAsSuch) {
  const ArmKinematics k;
  EXPECT_EQ(k.Solve({{1.2, 0.0, 0.3}, kPi / 2, 0.0}).status, IkStatus::kOutOfReach);
  EXPECT_EQ(k.Solve({{0.2, 0.0, 1.5}, 0.0, 0.0}).status, IkStatus::kOutOfReach);
  EXPECT_TRUE(k.AllSolutions({{1.2, 0.0, 0.3}, kPi / 2, 0.0}).empty());
  // Geometrically reachable, but only by bending j2 beyond its limits: pointing straight up
  // with the grasp centre just above the shoulder.
  const GripperPose folded{{0.30, 0.0, 0.30}, 0.0, 0.0};
  EXPECT_FALSE(k.AllSolutions(folded).empty());
  const IkResult r = k.Solve(folded);
  EXPECT_EQ(r.status, IkStatus::kJointLimits);
  EXPECT_TRUE(r.solutions.empty());
  // A wrist roll beyond j5's limits (+-167.5 deg) is unreachable, unless the symmetric roll
  // is allowed.
  GripperPose rolled = k.Forward({0.2, 0.5, 0.8, 0.3, 0.0});
  rolled.roll = 3.1;
  IkOptions no_flip;
  no_flip.allow_flip = false;
  EXPECT_EQ(k.Solve(rolled, std::nullopt, no_flip).status, IkStatus::kJointLimits);
  no_flip.roll_symmetric = true;
  const IkResult sym = k.Solve(rolled, std::nullopt, no_flip);
  ASSERT_EQ(sym.status, IkStatus::kOk);
  EXPECT_NEAR(sym.best.q[4], WrapAngle(3.1 + kPi), 1e-9);
}

TEST(ArmKinematics, ChoosesAmongTheBranches) {
  const ArmKinematics k;
  const GripperPose target{{0.42, 0.05, 0.30}, 2.0, 0.2};
  const std::vector<IkSolution> all = k.AllSolutions(target);
  ASSERT_EQ(all.size(), 4u);
  // Default: unflipped, elbow up.
  const IkResult plain = k.Solve(target);
  ASSERT_EQ(plain.status, IkStatus::kOk);
  EXPECT_FALSE(plain.best.flipped);
  EXPECT_TRUE(plain.best.elbow_up);
  // Seeded near the elbow-down solution, it wins; forbidden, it is not returned.
  const IkSolution* down = nullptr;
  for (const IkSolution& s : all) {
    if (!s.flipped && !s.elbow_up) down = &s;
  }
  ASSERT_NE(down, nullptr);
  if (k.WithinLimits(down->q)) {
    const IkResult seeded = k.Solve(target, down->q);
    EXPECT_FALSE(seeded.best.elbow_up);
    IkOptions up_only;
    up_only.allow_elbow_down = false;
    for (const IkSolution& s : k.Solve(target, down->q, up_only).solutions) EXPECT_TRUE(s.elbow_up);
  }
  // Behind the arm's axis the unflipped branch cannot reach; the flipped one does.
  const JointVector leaning_back = {0.3, -0.9, -0.5, -0.3, 0.1};
  const GripperPose behind = k.Forward(leaning_back);
  ASSERT_LT(behind.position.x(), k.geometry().j1[0]);
  const IkResult b = k.Solve(behind);
  ASSERT_EQ(b.status, IkStatus::kOk);
  EXPECT_TRUE(b.best.flipped);
  EXPECT_LT(JointDistance(k.Solve(behind, leaning_back).best.q, leaning_back), 1e-9);
  for (const IkSolution& s : b.solutions) {
    EXPECT_LT((k.GraspFrame(s.q).translation() - behind.position).norm(), 1e-9);
  }
  IkOptions no_flip;
  no_flip.allow_flip = false;
  const IkResult nf = k.Solve(behind, std::nullopt, no_flip);
  for (const IkSolution& s : nf.solutions) EXPECT_FALSE(s.flipped);
  // Without the flipped branch the pose is out of reach or beyond the limits.
  EXPECT_NE(nf.status, IkStatus::kOk);
}

TEST(ArmKinematics, RollForAClosingDirectionAlignsTheFingers) {
  const ArmKinematics k;
  std::mt19937 rng(3);
  int checked = 0;
  for (int n = 0; n < 200; ++n) {
    const Eigen::Vector3d p(std::uniform_real_distribution<double>(0.3, 0.5)(rng),
                            std::uniform_real_distribution<double>(-0.2, 0.2)(rng), 0.25);
    const double pitch = std::uniform_real_distribution<double>(2.2, kPi)(rng);
    const double yaw = std::uniform_real_distribution<double>(-kPi, kPi)(rng);
    const Eigen::Vector3d closing(std::cos(yaw), std::sin(yaw), 0.0);
    const double roll = k.RollForClosingDirection(p, pitch, closing);
    EXPECT_LE(std::fabs(roll), kPi / 2 + 1e-9);
    const Eigen::Isometry3d f = k.PoseToFrame({p, pitch, roll});
    const Eigen::Vector3d axis = f.linear().col(2);
    const Eigen::Vector3d expected = (closing - closing.dot(axis) * axis).normalized();
    // Fingers close along the gripper's y axis.
    EXPECT_GT(std::fabs(f.linear().col(1).dot(expected)), 1 - 1e-9);
    ++checked;
  }
  EXPECT_EQ(checked, 200);
}

}  // namespace
}  // namespace youbot::autonomy::manipulation
