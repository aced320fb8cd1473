#include "model/gen/reduce_tree.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include <urdf_model/model.h>

namespace icub::model::gen {
namespace {

const char* joint_type_name(int type) {
  switch (type) {
    case urdf::Joint::REVOLUTE:
      return "revolute";
    case urdf::Joint::CONTINUOUS:
      return "continuous";
    case urdf::Joint::PRISMATIC:
      return "prismatic";
    case urdf::Joint::FLOATING:
      return "floating";
    case urdf::Joint::PLANAR:
      return "planar";
    case urdf::Joint::FIXED:
      return "fixed";
    default:
      return "unknown";
  }
}

bool is_movable(int type) { return type != urdf::Joint::FIXED && type != urdf::Joint::UNKNOWN; }

std::string quoted(const std::string& s) { return "'" + s + "'"; }

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

Transform pose_to_transform(const urdf::Pose& pose) {
  Transform X;
  X.R = quaternion_to_matrix(pose.rotation.x, pose.rotation.y, pose.rotation.z, pose.rotation.w);
  X.p = {pose.position.x, pose.position.y, pose.position.z};
  return X;
}

// Unit joint axis; throws if it cannot be normalised.
Vec3 unit_axis(const urdf::Joint& joint) {
  const Vec3 a{joint.axis.x, joint.axis.y, joint.axis.z};
  const double n = norm(a);
  if (!(n > 1e-12) || !std::isfinite(n)) {
    throw GenError("joint " + quoted(joint.name) + ": axis has zero length");
  }
  return (1.0 / n) * a;
}

// Transform parent link -> child link of a joint that is fixed, or locked at value.
Transform locked_joint_transform(const urdf::Joint& joint, double value) {
  const Transform origin = pose_to_transform(joint.parent_to_joint_origin_transform);
  if (!is_movable(joint.type) || value == 0.0) return origin;
  const Vec3 u = unit_axis(joint);
  Transform motion;
  if (joint.type == urdf::Joint::PRISMATIC) {
    motion.p = value * u;
  } else {
    motion.R = axis_angle_to_matrix(u, value);
  }
  return origin * motion;
}

std::vector<urdf::JointSharedPtr> sorted_child_joints(const urdf::Link& link) {
  std::vector<urdf::JointSharedPtr> joints = link.child_joints;
  std::sort(joints.begin(), joints.end(),
            [](const urdf::JointSharedPtr& a, const urdf::JointSharedPtr& b) {
              return a->name < b->name;
            });
  return joints;
}

struct LinkPlacement {
  int body = 0;
  Transform X_BL;  // link frame in its body frame
};

// One link's <inertial> in a frame F: mass, centre of mass and inertia about it, F axes.
struct Piece {
  double m;
  Vec3 c;
  Mat3 I;
};

Piece inertial_piece(const urdf::Inertial& in, const Transform& X_FL) {
  const Transform X_FI = X_FL * pose_to_transform(in.origin);
  Mat3 I_I;
  I_I(0, 0) = in.ixx;
  I_I(0, 1) = in.ixy;
  I_I(0, 2) = in.ixz;
  I_I(1, 0) = in.ixy;
  I_I(1, 1) = in.iyy;
  I_I(1, 2) = in.iyz;
  I_I(2, 0) = in.ixz;
  I_I(2, 1) = in.iyz;
  I_I(2, 2) = in.izz;
  return {in.mass, X_FI.p, X_FI.R * I_I * transpose(X_FI.R)};
}

struct Lumped {
  double mass = 0.0;
  Vec3 com;
  std::array<double, 6> inertia{};  // about com: xx, xy, xz, yy, yz, zz
};

// Mass sum, mass-weighted CoM, inertias shifted to it (parallel axes), symmetrised.
Lumped lump(const std::vector<Piece>& pieces) {
  double m = 0.0;
  Vec3 mc{0.0, 0.0, 0.0};
  for (const Piece& piece : pieces) {
    m += piece.m;
    mc = mc + piece.m * piece.c;
  }
  // A single piece keeps its CoM bit for bit (so a reduced URDF regenerates to itself).
  Vec3 com{0.0, 0.0, 0.0};
  if (pieces.size() == 1) {
    com = pieces[0].c;
  } else if (m > 0.0) {
    com = {mc.x / m, mc.y / m, mc.z / m};
  }
  Mat3 I = zero_mat3();
  for (const Piece& piece : pieces) {
    const Vec3 d = piece.c - com;
    const double d2 = dot(d, d);
    Mat3 shift;
    shift(0, 0) = piece.m * (d2 - d.x * d.x);
    shift(0, 1) = -piece.m * d.x * d.y;
    shift(0, 2) = -piece.m * d.x * d.z;
    shift(1, 0) = shift(0, 1);
    shift(1, 1) = piece.m * (d2 - d.y * d.y);
    shift(1, 2) = -piece.m * d.y * d.z;
    shift(2, 0) = shift(0, 2);
    shift(2, 1) = shift(1, 2);
    shift(2, 2) = piece.m * (d2 - d.z * d.z);
    I = I + piece.I + shift;
  }
  Lumped out;
  out.mass = m;
  out.com = com;
  // Symmetrise: the upper triangle, averaged with the lower one.
  out.inertia = {I(0, 0), 0.5 * (I(0, 1) + I(1, 0)), 0.5 * (I(0, 2) + I(2, 0)),
                 I(1, 1), 0.5 * (I(1, 2) + I(2, 1)), I(2, 2)};
  return out;
}

}  // namespace

ReducedModel reduce_tree(const urdf::ModelInterface& urdf, const ReductionSpec& spec) {
  ReducedModel out;
  out.robot_name = urdf.getName();
  const urdf::LinkConstSharedPtr root = urdf.getRoot();
  if (!root) throw GenError("the URDF has no root link");

  // Controlled joints: known, movable with one rotational degree of freedom, listed once.
  std::map<std::string, int> controlled;  // joint name -> index in spec.joints
  for (std::size_t k = 0; k < spec.joints.size(); ++k) {
    const std::string& name = spec.joints[k];
    const auto it = urdf.joints_.find(name);
    if (it == urdf.joints_.end()) {
      throw GenError("controlled joint " + quoted(name) + " is not a <joint> of the URDF");
    }
    const int type = it->second->type;
    if (type == urdf::Joint::PRISMATIC) {
      throw GenError("controlled joint " + quoted(name) +
                     " is prismatic; only revolute and continuous joints can be controlled");
    }
    if (type != urdf::Joint::REVOLUTE && type != urdf::Joint::CONTINUOUS) {
      throw GenError("controlled joint " + quoted(name) + " is " + joint_type_name(type) +
                     "; only revolute and continuous joints can be controlled");
    }
    if (!controlled.emplace(name, static_cast<int>(k)).second) {
      throw GenError("controlled joint " + quoted(name) + " is listed twice");
    }
  }

  // Locks: known movable joints that are not controlled.
  std::map<std::string, double> lock_values;
  for (const auto& [name, value] : spec.locks) {
    const auto it = urdf.joints_.find(name);
    if (it == urdf.joints_.end()) {
      throw GenError("--lock " + quoted(name) + ": no <joint> of that name in the URDF");
    }
    if (controlled.count(name) != 0) {
      throw GenError("--lock " + quoted(name) + ": the joint is controlled and cannot be locked");
    }
    const int type = it->second->type;
    if (!is_movable(type)) {
      throw GenError("--lock " + quoted(name) + ": the joint is " + joint_type_name(type) +
                     ", there is nothing to lock");
    }
    if ((type == urdf::Joint::FLOATING || type == urdf::Joint::PLANAR) && value != 0.0) {
      throw GenError("--lock " + quoted(name) + ": a " + joint_type_name(type) +
                     " joint can only be locked at its origin (value 0)");
    }
    if (!lock_values.emplace(name, value).second) {
      throw GenError("--lock " + quoted(name) + ": given twice");
    }
  }

  // Walk the tree from the root: place every link in its body.
  const std::size_t nj = spec.joints.size();
  out.bodies.resize(nj + 1);
  out.bodies[0].name = root->name;
  out.bodies[0].axis = {0.0, 0.0, 0.0};
  std::vector<int> joint_parent_body(nj, -1);
  std::vector<std::string> joint_parent_link(nj);
  std::map<std::string, LinkPlacement> placement;

  struct Pending {
    urdf::LinkConstSharedPtr link;
    LinkPlacement where;
  };
  std::vector<Pending> stack;  // depth-first, children in joint-name order
  stack.push_back({root, {0, Transform{}}});
  while (!stack.empty()) {
    const Pending cur = stack.back();
    stack.pop_back();
    placement[cur.link->name] = cur.where;
    out.bodies[static_cast<std::size_t>(cur.where.body)].links.push_back(cur.link->name);
    const auto children = sorted_child_joints(*cur.link);
    std::vector<Pending> next;
    for (const urdf::JointSharedPtr& joint : children) {
      const auto child_it = urdf.links_.find(joint->child_link_name);
      if (child_it == urdf.links_.end()) {
        throw GenError("joint " + quoted(joint->name) + ": child link " +
                       quoted(joint->child_link_name) + " does not exist");
      }
      const auto ctrl = controlled.find(joint->name);
      if (ctrl != controlled.end()) {
        const auto k = static_cast<std::size_t>(ctrl->second);
        ReducedBody& body = out.bodies[k + 1];
        body.name = joint->child_link_name;
        body.joint_name = joint->name;
        body.continuous = joint->type == urdf::Joint::CONTINUOUS;
        body.X_PJ = cur.where.X_BL * pose_to_transform(joint->parent_to_joint_origin_transform);
        body.axis = unit_axis(*joint);
        if (std::fabs(norm(Vec3{joint->axis.x, joint->axis.y, joint->axis.z}) - 1.0) > 1e-3) {
          out.warnings.push_back("joint " + quoted(joint->name) +
                                 ": axis is far from unit length; normalised");
        }
        JointLimits& lim = body.limits;
        body.has_limit_tag = static_cast<bool>(joint->limits);
        if (body.continuous) {
          lim.lower = -kUnboundedLimit;
          lim.upper = kUnboundedLimit;
          lim.effort = joint->limits ? joint->limits->effort : kUnboundedLimit;
          lim.velocity = joint->limits ? joint->limits->velocity : kUnboundedLimit;
        } else {
          if (!joint->limits)
            throw GenError("joint " + quoted(joint->name) + ": revolute joint without <limit>");
          lim.lower = joint->limits->lower;
          lim.upper = joint->limits->upper;
          lim.effort = joint->limits->effort;
          lim.velocity = joint->limits->velocity;
        }
        if (joint->dynamics) {
          lim.damping = joint->dynamics->damping;
          lim.friction = joint->dynamics->friction;
        }
        joint_parent_body[k] = cur.where.body;
        joint_parent_link[k] = cur.link->name;
        next.push_back({child_it->second, {static_cast<int>(k + 1), Transform{}}});
      } else {
        double value = 0.0;
        if (is_movable(joint->type)) {
          const auto lk = lock_values.find(joint->name);
          if (lk != lock_values.end()) value = lk->second;
          out.locked.push_back({joint->name, value});
          if ((joint->type == urdf::Joint::REVOLUTE || joint->type == urdf::Joint::PRISMATIC) &&
              joint->limits && (value < joint->limits->lower || value > joint->limits->upper)) {
            out.warnings.push_back("locked joint " + quoted(joint->name) + " at " + num(value) +
                                   ", outside its limits [" + num(joint->limits->lower) + ", " +
                                   num(joint->limits->upper) + "]");
          }
        }
        next.push_back({child_it->second,
                        {cur.where.body, cur.where.X_BL * locked_joint_transform(*joint, value)}});
      }
    }
    // Push in reverse so that children are visited in joint-name order.
    for (auto it = next.rbegin(); it != next.rend(); ++it) stack.push_back(*it);
  }
  std::sort(out.locked.begin(), out.locked.end(),
            [](const LockedJoint& a, const LockedJoint& b) { return a.name < b.name; });

  // Parents first: the body a controlled joint hangs from must come before the joint's own body.
  for (std::size_t k = 0; k < nj; ++k) {
    const int pb = joint_parent_body[k];
    if (pb < 0) {
      throw GenError("controlled joint " + quoted(spec.joints[k]) +
                     " is not reachable from the root link " + quoted(root->name));
    }
    ReducedBody& body = out.bodies[k + 1];
    if (pb > static_cast<int>(k + 1)) {
      const std::string& before = spec.joints[static_cast<std::size_t>(pb - 1)];
      throw GenError("controlled joint order: " + quoted(spec.joints[k]) + " must come after " +
                     quoted(before) + " (its parent link " + quoted(joint_parent_link[k]) +
                     " is moved by " + quoted(before) + ")");
    }
    body.parent = pb;
  }

  // Lump inertials: mass sum, mass-weighted CoM, rotated and shifted inertias. Note the links
  // whose inertia diagonal is the placeholder value on the way.
  const double placeholder = spec.placeholder_inertia;
  for (std::size_t b = 0; b < out.bodies.size(); ++b) {
    ReducedBody& body = out.bodies[b];
    std::vector<Piece> pieces;
    for (const std::string& link_name : body.links) {
      const urdf::Link& link = *urdf.links_.at(link_name);
      if (!link.inertial) continue;
      const urdf::Inertial& in = *link.inertial;
      out.urdf_total_mass += in.mass;
      if (in.mass < 0.0) out.warnings.push_back("link " + quoted(link_name) + ": negative mass");
      pieces.push_back(inertial_piece(in, placement.at(link_name).X_BL));
      if (placeholder > 0.0 && in.ixx == placeholder && in.iyy == placeholder &&
          in.izz == placeholder) {
        out.placeholders.push_back(
            {link_name, static_cast<int>(b), in.mass, pieces.back().c, placeholder});
      }
    }
    const Lumped lumped = lump(pieces);
    body.mass = lumped.mass;
    body.com = lumped.com;
    body.inertia = lumped.inertia;
  }
  std::sort(out.placeholders.begin(), out.placeholders.end(),
            [](const PlaceholderLink& a, const PlaceholderLink& b) { return a.link < b.link; });

  // Frames of interest.
  std::set<std::string> frame_names;
  for (const std::string& name : spec.frames) {
    if (!frame_names.insert(name).second)
      throw GenError("frame " + quoted(name) + " is listed twice");
    const auto it = placement.find(name);
    if (it == placement.end()) {
      throw GenError("frame " + quoted(name) + " is not a <link> of the URDF");
    }
    ReducedFrame frame;
    frame.name = name;
    frame.body = it->second.body;
    frame.X_BF = it->second.X_BL;
    frame.is_body = out.bodies[static_cast<std::size_t>(frame.body)].name == name;
    out.frames.push_back(frame);
  }

  // F/T sensors: fixed joints inside a body. The child side is the sensor joint's child link and
  // everything below it up to the controlled joints, placed in the sensor frame (the child link
  // frame) by the same fixed and locked transforms as the bodies.
  std::set<std::string> sensor_names;
  for (const std::string& name : spec.ft_sensors) {
    if (!sensor_names.insert(name).second)
      throw GenError("F/T sensor " + quoted(name) + " is listed twice");
    const auto it = urdf.joints_.find(name);
    if (it == urdf.joints_.end()) {
      throw GenError("F/T sensor " + quoted(name) + " is not a <joint> of the URDF");
    }
    const urdf::Joint& joint = *it->second;
    if (joint.type != urdf::Joint::FIXED) {
      throw GenError("F/T sensor " + quoted(name) + " is a " + joint_type_name(joint.type) +
                     " joint; an F/T sensor must be a fixed joint");
    }
    const auto parent = placement.find(joint.parent_link_name);
    const auto child = placement.find(joint.child_link_name);
    if (parent == placement.end() || child == placement.end() ||
        parent->second.body != child->second.body) {
      throw GenError("F/T sensor " + quoted(name) + ": links " + quoted(joint.parent_link_name) +
                     " and " + quoted(joint.child_link_name) + " are not in the same body");
    }
    FtSensor sensor;
    sensor.name = name;
    sensor.frame_link = joint.child_link_name;
    sensor.body = child->second.body;
    sensor.X_BS = child->second.X_BL;

    std::vector<Piece> pieces;
    std::set<std::string> side;
    std::vector<std::pair<urdf::LinkConstSharedPtr, Transform>> stack_s;
    stack_s.emplace_back(urdf.links_.at(joint.child_link_name), Transform{});
    while (!stack_s.empty()) {
      const auto [link, X_SL] = stack_s.back();
      stack_s.pop_back();
      sensor.links.push_back(link->name);
      side.insert(link->name);
      if (link->inertial) pieces.push_back(inertial_piece(*link->inertial, X_SL));
      std::vector<std::pair<urdf::LinkConstSharedPtr, Transform>> next;
      for (const urdf::JointSharedPtr& j : sorted_child_joints(*link)) {
        if (controlled.count(j->name) != 0) continue;
        double value = 0.0;
        if (is_movable(j->type)) {
          const auto lk = lock_values.find(j->name);
          if (lk != lock_values.end()) value = lk->second;
        }
        next.emplace_back(urdf.links_.at(j->child_link_name),
                          X_SL * locked_joint_transform(*j, value));
      }
      for (auto n = next.rbegin(); n != next.rend(); ++n) stack_s.push_back(*n);
    }
    const Lumped lumped = lump(pieces);
    sensor.mass = lumped.mass;
    sensor.com = lumped.com;
    sensor.inertia = lumped.inertia;

    // Bodies below: hung from a child-side link, or from a body below (parents come first).
    std::vector<bool> below(out.bodies.size(), false);
    for (std::size_t k = 0; k < nj; ++k) {
      const std::size_t b = k + 1;
      below[b] = side.count(joint_parent_link[k]) != 0 ||
                 below[static_cast<std::size_t>(out.bodies[b].parent)];
      if (!below[b]) continue;
      if (b >= 32) {
        throw GenError("F/T sensor " + quoted(name) + ": body " + std::to_string(b) + " (" +
                       quoted(out.bodies[b].name) +
                       ") is below it, beyond the 32 bits of the child_bodies mask");
      }
      sensor.child_bodies |= std::uint32_t{1} << b;
    }
    out.ft_sensors.push_back(std::move(sensor));
  }
  return out;
}

}  // namespace icub::model::gen
