// Plain constexpr description of a reduced rigid-body tree, as the generator (model/gen) writes it.
//
// The generated header holds URDF-faithful numbers: every transform is the URDF's own (after
// lumping), every axis the URDF axis normalised. model::Model (model/model.hpp) turns this into
// the representation the algorithms prefer; keep this file free of Eigen so it stays constexpr.
#pragma once

namespace icub::model {

// Rigid transform X_AB: pose of frame B in frame A. p_A = R_AB * p_B + p_AB.
// R is row-major: R[3 * row + col].
struct RawTransform {
  double R[9];
  double p[3];
};

// One body of the reduced tree: a URDF link whose parent joint is controlled (or the root), with
// every fixed or locked descendant lumped into it.
struct RawBody {
  const char* name;        // URDF link name
  const char* joint_name;  // URDF name of the controlled joint to the parent; "" for the root
  int parent;              // index of the parent body; -1 for the root (parents precede children)
  RawTransform X_PJ;       // joint frame in the parent body frame at q = 0 (URDF joint origin)
  double axis_J[3];        // unit joint axis, joint frame (= this body's frame); zero for the root
  double mass;             // kg, lumped
  double p_BCom[3];        // centre of mass, body frame, m
  double I_Com[6];         // rotational inertia about the CoM, body axes: xx, xy, xz, yy, yz, zz
};

// Limits of one controlled joint, from the URDF <limit> and <dynamics> elements.
struct RawJointLimits {
  double lower_rad;
  double upper_rad;
  double effort_Nm;
  double velocity_radps;
  double damping_Nmsprad;
  double friction_Nm;
};

// A frame of interest rigidly attached to a body.
struct RawFrame {
  const char* name;  // URDF link name
  int body;          // index of the body it is attached to
  RawTransform X_BF; // pose in the body frame
};

// A URDF movable joint that the reduction locked, with the value it is locked at.
struct RawLockedJoint {
  const char* name;
  double value;  // rad (revolute) or m (prismatic)
};

}  // namespace icub::model
