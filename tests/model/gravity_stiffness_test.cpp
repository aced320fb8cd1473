// The gravity stiffness of a posture (model/gravity_stiffness.hpp): symmetric, an inverted
// pendulum's m g h at the stance ankle, nothing from the free leg's far joints beyond its own
// weight, and the same matrix wherever the robot stands.
#include "model/gravity_stiffness.hpp"

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "model/centroidal.hpp"
#include "model/kinematics.hpp"
#include "model/postures.hpp"

namespace icub::model {
namespace {

ConfigVector home() {
  ConfigVector q = neutral_configuration();
  q.tail<kNumJoints>() = home_posture_rad();
  return q;
}

int joint(std::string_view name) {
  for (int j = 0; j < kNumJoints; ++j) {
    if (kJointNames[j] == name) return j;
  }
  ADD_FAILURE() << "no joint " << name;
  return 0;
}

TEST(GravityStiffness, IsSymmetricAndTipsLikeAnInvertedPendulumAtTheStanceAnkle) {
  const Model& m = icub_model();
  Data data;
  JointMatrix G;
  const ConfigVector q = home();
  gravity_stiffness(m, data, q, Frame::kLeftSole, G);
  EXPECT_LT((G - G.transpose()).cwiseAbs().maxCoeff(), 1e-6);
  // The ankle pitch tips the whole robot about an axis a few cm above the sole: m g h, h the
  // CoM's height above that axis (less than 0.1 m above the sole).
  forward_kinematics(m, data, q);
  center_of_mass(m, data);
  const double mg = data.mass_kg * -m.gravity_W.z();
  const double z_sole = frame_pose(data, Frame::kLeftSole).p.z();
  const double z_com = data.p_WCom.z();
  const double ankle = G(joint("l_ankle_pitch"), joint("l_ankle_pitch"));
  EXPECT_LT(ankle, mg * (z_com - z_sole));
  EXPECT_GT(ankle, mg * (z_com - z_sole - 0.1));
  // The free (right) foot's ankle carries only the foot: two orders of magnitude less.
  EXPECT_LT(std::abs(G(joint("r_ankle_pitch"), joint("r_ankle_pitch"))), 0.01 * ankle);
  const Eigen::SelfAdjointEigenSolver<JointMatrix> eig(G);
  EXPECT_GT(eig.eigenvalues().maxCoeff(), ankle);  // the coupled chain tips more than one joint
}

TEST(GravityStiffness, DoesNotDependOnWhereTheRobotStands) {
  const Model& m = icub_model();
  Data data;
  JointMatrix G0, G1;
  ConfigVector q = home();
  gravity_stiffness(m, data, q, Frame::kRightSole, G0);
  q.head<3>() << 0.4, -1.2, 0.3;  // elsewhere, and
  q.segment<4>(3) = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Vec3::UnitZ())).coeffs();  // turned
  gravity_stiffness(m, data, q, Frame::kRightSole, G1);
  EXPECT_LT((G0 - G1).cwiseAbs().maxCoeff(), 1e-5 * G0.cwiseAbs().maxCoeff());
}

}  // namespace
}  // namespace icub::model
