// Preallocated per-step workspace of the rigid-body algorithms (MuJoCo's mjData, Pinocchio's
// Data). Fixed size: construct once, reuse every tick; no algorithm allocates.
#pragma once

#include "model/model.hpp"

namespace icub::model {

struct Data {
  // Kinematics (forward_kinematics).
  std::array<Se3, kNumBodies> X_PB{};  // body in its parent's frame
  std::array<Se3, kNumBodies> X_WB{};  // body in world
  std::array<Se3, kNumFrames> X_WF{};  // frames of interest in world
  std::array<Motion, kNumBodies> v{};  // body spatial velocity, body coordinates
  std::array<Motion, kNumBodies>
      a_bias{};  // body spatial acceleration for vdot = 0 (mixed), body coordinates

  // Dynamics workspaces.
  std::array<Motion, kNumBodies> a{};    // spatial acceleration, body coordinates (RNEA, ABA)
  std::array<Force, kNumBodies> f{};     // RNEA body forces, body coordinates
  std::array<Force, kNumBodies> h{};     // body momenta accumulated over subtrees, body coordinates
  std::array<Inertia, kNumBodies> Ic{};  // composite inertia of each subtree, body coordinates
  std::array<Mat6, kNumBodies> IA{};     // ABA articulated inertias
  std::array<Vec6, kNumBodies> pA{};     // ABA bias forces
  std::array<Vec6, kNumBodies> U{};      // ABA IA * S
  std::array<double, kNumBodies> D{};    // ABA S^T IA S
  std::array<double, kNumBodies> u{};    // ABA tau - S^T pA
  std::array<Motion, kNumBodies> c{};    // ABA velocity-product accelerations

  // Results.
  MassMatrix M = MassMatrix::Zero();            // crba: mixed mass matrix, full symmetric
  VelocityVector tau = VelocityVector::Zero();  // rnea: generalised forces (mixed)
  VelocityVector nle = VelocityVector::Zero();  // nonlinear_effects: C(q, v) v + g(q)
  VelocityVector ddq = VelocityVector::Zero();  // aba: accelerations (mixed)

  double mass_kg = 0.0;                             // centroidal_map / center_of_mass
  Vec3 p_WCom = Vec3::Zero();                       // m, world
  Vec3 v_WCom = Vec3::Zero();                       // m/s, world (centroidal_bias)
  ComJacobian J_WCom = ComJacobian::Zero();         // centroidal_map
  CentroidalMatrix A_G = CentroidalMatrix::Zero();  // centroidal_map: h_G = A_G v
  Vec6 h_G = Vec6::Zero();       // centroidal_bias: momentum about the CoM, world
  Vec6 Adot_G_v = Vec6::Zero();  // centroidal_bias: dA_G/dt v
};

}  // namespace icub::model
