// The gravity stiffness of a posture: G = -d^2 V / dq^2 over the joints, V = m g z_com the
// potential of gravity, with the floating base placed so that one frame (a sole standing on the
// ground) keeps its world pose. Positive eigenvalues are the directions gravity tips the robot
// over (an inverted pendulum's m g h); a joint-space stiffness K holds the posture statically
// when K - G is positive definite. Central differences of the CoM height (step 1e-4 rad,
// relative error about 1e-8). 23 x 23 forward kinematics: for configure time and tests, not the
// tick. Allocation-free.
#pragma once

#include "model/data.hpp"
#include "model/model.hpp"

namespace icub::model {

using JointMatrix = Eigen::Matrix<double, kNumJoints, kNumJoints>;

// q: the posture (base pose and joints; the base pose gives the fixed frame's world pose).
// data: workspace. G (N m/rad): symmetric.
void gravity_stiffness(const Model& model, Data& data, const ConfigVector& q, Frame fixed,
                       JointMatrix& G) noexcept;

}  // namespace icub::model
