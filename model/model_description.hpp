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
  const char* name;   // URDF link name
  int body;           // index of the body it is attached to
  RawTransform X_BF;  // pose in the body frame
};

// A URDF movable joint that the reduction locked, with the value it is locked at.
struct RawLockedJoint {
  const char* name;
  double value;  // rad (revolute) or m (prismatic)
};

// A six-axis force/torque sensor: a URDF fixed joint between two links of one body. It measures
// the wrench that the parent side applies to the child side; the child side's own inertia (the
// links below the sensor in the same body) is part of what it measures, so it is given here to
// compensate for it. Bodies moved by controlled joints below the child side act on the sensor
// through those joints; child_bodies lists them.
struct RawFtSensor {
  const char* name;        // URDF name of the sensor's fixed joint
  const char* frame_link;  // the joint's child link; the sensor frame S is this link's frame
  int body;                // index of the body both links belong to
  RawTransform X_BS;       // sensor frame in the body frame
  double mass;             // kg, the child-side links of this body (not crossing controlled joints)
  double p_SCom[3];        // their centre of mass, sensor frame, m
  double I_Com[6];         // their inertia about that CoM, sensor axes: xx, xy, xz, yy, yz, zz
  unsigned child_bodies;   // bit b set: body b's path to the root crosses the sensor joint
};

// A URDF link whose <inertia> diagonal (ixx, iyy, izz) is exactly the placeholder value: an
// isotropic I_diag * E that the source inflated (Gazebo stability), lumped into `body`. Isotropic
// means the same in every axes, so these numbers are enough to replace it: add
// (I_new - I_diag * E), in body axes, about p_BCom. The link's products of inertia (ixy, ixz,
// iyz), if any, are not part of the placeholder and stay in the body.
struct RawPlaceholderLink {
  const char* link;  // URDF link name
  int body;          // index of the body it is lumped into (or is)
  double mass;       // kg, the link's own mass
  double p_BCom[3];  // the link's centre of mass, body frame, m
  double I_diag;     // kg m^2, each diagonal entry of the placeholder
};

}  // namespace icub::model
