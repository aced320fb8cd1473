#include "tests/tools/oracle_models.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <system_error>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <kdl_parser/kdl_parser.hpp>
#include <tinyxml2.h>

#ifndef ICUB_REDUCED_URDF_PATH
#error "ICUB_REDUCED_URDF_PATH must name the reduced URDF of the compiled-in model"
#endif
#ifndef ICUB_REFERENCE_DIR
#error "ICUB_REFERENCE_DIR must name the folder of the public iCub reference URDF"
#endif

namespace icub::testing {
namespace {

using tinyxml2::XMLDocument;
using tinyxml2::XMLElement;

[[noreturn]] void fail(const std::string& source, const std::string& what) {
  throw std::runtime_error(source + ": " + what);
}

// The <robot> element of a parsed URDF, or an error naming the source.
XMLElement* parse_robot(XMLDocument& doc, const std::string& urdf_text, const std::string& source) {
  if (doc.Parse(urdf_text.c_str(), urdf_text.size()) != tinyxml2::XML_SUCCESS) {
    fail(source, std::string("not well-formed XML: ") + doc.ErrorStr());
  }
  XMLElement* robot = doc.FirstChildElement("robot");
  if (robot == nullptr) fail(source, "no <robot> element");
  return robot;
}

// Name of the one link that is no joint's child.
std::string root_link_name(const XMLElement* robot, const std::string& source) {
  std::set<std::string> links, children;
  for (const XMLElement* e = robot->FirstChildElement("link"); e;
       e = e->NextSiblingElement("link")) {
    if (const char* name = e->Attribute("name")) links.insert(name);
  }
  for (const XMLElement* j = robot->FirstChildElement("joint"); j;
       j = j->NextSiblingElement("joint")) {
    const XMLElement* child = j->FirstChildElement("child");
    if (child != nullptr && child->Attribute("link") != nullptr)
      children.insert(child->Attribute("link"));
  }
  std::string root;
  for (const std::string& l : links) {
    if (children.count(l) != 0) continue;
    if (!root.empty()) fail(source, "several root links: " + root.append(", ").append(l));
    root = l;
  }
  if (root.empty()) fail(source, "no root link");
  return root;
}

// Deletes the direct children of `parent` with one of the given element names.
void delete_children(XMLElement* parent, std::initializer_list<std::string_view> names) {
  for (XMLElement* e = parent->FirstChildElement(); e != nullptr;) {
    XMLElement* next = e->NextSiblingElement();
    for (std::string_view n : names) {
      if (n == e->Name()) {
        parent->DeleteChild(e);
        break;
      }
    }
    e = next;
  }
}

// Adds, as the first children of <robot>, a massless link and a joint of the given type from it
// to the root link (identity origin).
void add_dummy_root(XMLDocument& doc, XMLElement* robot, const std::string& root,
                    const char* link_name, const char* joint_name, const char* joint_type) {
  XMLElement* link = doc.NewElement("link");
  link->SetAttribute("name", link_name);
  XMLElement* joint = doc.NewElement("joint");
  joint->SetAttribute("name", joint_name);
  joint->SetAttribute("type", joint_type);
  XMLElement* parent = joint->InsertNewChildElement("parent");
  parent->SetAttribute("link", link_name);
  XMLElement* child = joint->InsertNewChildElement("child");
  child->SetAttribute("link", root.c_str());
  robot->InsertFirstChild(link);
  robot->InsertAfterChild(link, joint);
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// Three numbers from a space-separated attribute (URDF xyz, rpy), zeros when absent.
Eigen::Vector3d triple(const XMLElement* e, const char* name, const std::string& source) {
  Eigen::Vector3d out = Eigen::Vector3d::Zero();
  const char* text = e != nullptr ? e->Attribute(name) : nullptr;
  if (text == nullptr) return out;
  std::istringstream in(text);
  if (!(in >> out.x() >> out.y() >> out.z()))
    fail(source, std::string("bad ") + name + "=\"" + text + "\"");
  return out;
}

// URDF rpy: R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Matrix3d rpy_to_matrix(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Vector3d matrix_to_rpy(const Eigen::Matrix3d& R) {
  return {std::atan2(R(2, 1), R(2, 2)), std::atan2(-R(2, 0), std::hypot(R(0, 0), R(1, 0))),
          std::atan2(R(1, 0), R(0, 0))};
}

// Rewrites an <inertial> in principal axes: origin rpy = the axes, diagonal <inertia> sorted in
// decreasing order (MuJoCo's own order). MuJoCo 2.2.2 diagonalises a full inertia with
// mju_eig3, which stops after a few Jacobi sweeps: on the iCub chest it reconstructs the
// inertia with a 1.2e-8 kg m^2 error (1e-7 relative), which would swamp the comparison. A
// diagonal input passes through exactly. The rotational inertia itself is unchanged (to 1e-17).
void principal_axes(XMLElement* inertial, const std::string& source) {
  XMLElement* origin = inertial->FirstChildElement("origin");
  XMLElement* inertia = inertial->FirstChildElement("inertia");
  if (inertia == nullptr) fail(source, "<inertial> without <inertia>");
  double v[6] = {};
  const char* names[6] = {"ixx", "ixy", "ixz", "iyy", "iyz", "izz"};
  for (int k = 0; k < 6; ++k) {
    if (inertia->QueryDoubleAttribute(names[k], &v[k]) != tinyxml2::XML_SUCCESS) {
      fail(source, std::string("<inertia> without a numeric ") + names[k]);
    }
  }
  Eigen::Matrix3d I;
  I << v[0], v[1], v[2], v[1], v[3], v[4], v[2], v[4], v[5];
  const Eigen::Matrix3d R0 = rpy_to_matrix(triple(origin, "rpy", source));
  const Eigen::Matrix3d I_link = R0 * I * R0.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(I_link);
  if (eig.info() != Eigen::Success) fail(source, "cannot diagonalise an inertia");
  // Eigen sorts increasing; reverse, and keep a proper rotation.
  Eigen::Matrix3d R;
  Eigen::Vector3d d;
  for (int k = 0; k < 3; ++k) {
    R.col(k) = eig.eigenvectors().col(2 - k);
    d[k] = eig.eigenvalues()[2 - k];
  }
  if (R.determinant() < 0.0) R.col(2) = -R.col(2);
  if (origin == nullptr) origin = inertial->InsertNewChildElement("origin");
  const Eigen::Vector3d rpy = matrix_to_rpy(R);
  origin->SetAttribute("rpy",
                       (number(rpy.x()) + " " + number(rpy.y()) + " " + number(rpy.z())).c_str());
  const double diag[6] = {d[0], 0.0, 0.0, d[1], 0.0, d[2]};
  for (int k = 0; k < 6; ++k) inertia->SetAttribute(names[k], number(diag[k]).c_str());
}

std::string print(const XMLDocument& doc) {
  tinyxml2::XMLPrinter printer;
  doc.Print(&printer);
  return printer.CStr();
}

}  // namespace

std::string reduced_urdf_path() { return ICUB_REDUCED_URDF_PATH; }

std::string reference_urdf_path() { return std::string(ICUB_REFERENCE_DIR) + "/model.urdf"; }

std::string read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open: " + std::generic_category().message(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) fail(path, "read failed");
  return text.str();
}

// ---------------------------------------------------------------------------------------------
// KDL

std::string kdl_urdf(const std::string& urdf_text, const std::string& source) {
  XMLDocument doc;
  XMLElement* robot = parse_robot(doc, urdf_text, source);
  const std::string root = root_link_name(robot, source);
  add_dummy_root(doc, robot, root, kKdlDummyRoot, "oracle_dummy_root_fixed_joint", "fixed");
  return print(doc);
}

KdlModel load_kdl_model(const std::string& urdf_path) {
  const std::string text = kdl_urdf(read_text_file(urdf_path), urdf_path);
  KdlModel kdl;
  if (!kdl_parser::treeFromString(text, kdl.tree)) {
    fail(urdf_path, "kdl_parser could not build a KDL tree (see its messages above)");
  }
  if (kdl.tree.getRootSegment()->first != kKdlDummyRoot) {
    fail(urdf_path,
         "KDL tree root is " + kdl.tree.getRootSegment()->first + ", expected " + kKdlDummyRoot);
  }

  // Movable joints by name, then ours and the locked ones.
  std::map<std::string, unsigned> q_nr;
  for (const auto& [name, element] : kdl.tree.getSegments()) {
    const KDL::Joint& joint = element.segment.getJoint();
    if (joint.getType() != KDL::Joint::None) q_nr[joint.getName()] = element.q_nr;
  }
  if (q_nr.size() != kdl.tree.getNrOfJoints()) fail(urdf_path, "KDL joint names are not unique");
  for (int j = 0; j < model::kNumJoints; ++j) {
    const auto it = q_nr.find(model::kJointNames[j]);
    if (it == q_nr.end()) fail(urdf_path, std::string("no movable joint ") + model::kJointNames[j]);
    kdl.joint[static_cast<std::size_t>(j)] = it->second;
    q_nr.erase(it);
  }
  // Index loop: the generated array holds a placeholder when there is no locked joint.
  for (int k = 0; k < model::generated::kNumLockedJoints; ++k) {  // NOLINT(modernize-loop-convert)
    const auto it = q_nr.find(model::generated::kLockedJoints[k].name);
    if (it == q_nr.end()) continue;  // the reduced URDF has no locked joints left
    kdl.locked.emplace_back(it->second, model::generated::kLockedJoints[k].value);
    q_nr.erase(it);
  }
  if (!q_nr.empty()) {
    fail(urdf_path, "movable joint " + q_nr.begin()->first +
                        " is neither controlled nor locked by the compiled-in model");
  }
  return kdl;
}

KDL::JntArray kdl_joint_positions(const KdlModel& kdl, const model::JointVector& q_joints) {
  KDL::JntArray q(kdl.tree.getNrOfJoints());
  for (int j = 0; j < model::kNumJoints; ++j)
    q(kdl.joint[static_cast<std::size_t>(j)]) = q_joints[j];
  for (const auto& [nr, value] : kdl.locked) q(nr) = value;
  return q;
}

KDL::Frame base_pose(const model::ConfigVector& q) {
  return {KDL::Rotation::Quaternion(q[3], q[4], q[5], q[6]), KDL::Vector(q[0], q[1], q[2])};
}

KdlMassProperties kdl_mass_properties(const KdlModel& kdl, const KDL::JntArray& q) {
  // Sum of every segment's inertia moved to the root frame by its pose there.
  KDL::RigidBodyInertia total = KDL::RigidBodyInertia::Zero();
  const std::function<void(KDL::SegmentMap::const_iterator, const KDL::Frame&)> visit =
      [&](KDL::SegmentMap::const_iterator it, const KDL::Frame& X_root_parent) {
        const KDL::Segment& s = it->second.segment;
        const double qi = s.getJoint().getType() == KDL::Joint::None ? 0.0 : q(it->second.q_nr);
        const KDL::Frame X_root_tip = X_root_parent * s.pose(qi);
        total = total + X_root_tip * s.getInertia();
        for (const auto& child : it->second.children) visit(child, X_root_tip);
      };
  const auto root = kdl.tree.getRootSegment();
  for (const auto& child : root->second.children) visit(child, KDL::Frame::Identity());

  KdlMassProperties out;
  out.mass_kg = total.getMass();
  out.p_Com = to_eigen(total.getCOG());
  const KDL::RotationalInertia I_o = total.getRotationalInertia();  // about the root origin
  Eigen::Matrix3d I;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) I(r, c) = I_o.data[3 * r + c];
  }
  const Eigen::Vector3d& c = out.p_Com;
  out.I_Com = I - out.mass_kg * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
  return out;
}

Eigen::Matrix3d to_eigen(const KDL::Rotation& R) {
  Eigen::Matrix3d out;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out(r, c) = R(r, c);
  }
  return out;
}

Eigen::Vector3d to_eigen(const KDL::Vector& p) { return {p.x(), p.y(), p.z()}; }

// ---------------------------------------------------------------------------------------------
// MuJoCo

std::string mujoco_urdf(const std::string& urdf_text, const std::string& source) {
  XMLDocument doc;
  XMLElement* robot = parse_robot(doc, urdf_text, source);
  const std::string root = root_link_name(robot, source);
  delete_children(robot, {"mujoco"});
  for (XMLElement* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
    delete_children(j, {"dynamics", "limit", "safety_controller", "calibration"});
  }
  for (XMLElement* l = robot->FirstChildElement("link"); l; l = l->NextSiblingElement("link")) {
    delete_children(l, {"visual", "collision"});
    if (XMLElement* inertial = l->FirstChildElement("inertial")) principal_axes(inertial, source);
  }
  // MuJoCo merges a URDF link named "world" into its world body.
  add_dummy_root(doc, robot, root, "world", kMujocoFreeJoint, "floating");

  XMLElement* mujoco = doc.NewElement("mujoco");
  XMLElement* compiler = mujoco->InsertNewChildElement("compiler");
  compiler->SetAttribute("fusestatic", "false");
  compiler->SetAttribute("discardvisual", "true");
  compiler->SetAttribute("balanceinertia", "false");
  compiler->SetAttribute("inertiafromgeom", "false");
  compiler->SetAttribute("boundmass", "0");
  compiler->SetAttribute("boundinertia", "0");
  compiler->SetAttribute("settotalmass", "-1");
  robot->InsertFirstChild(mujoco);
  return print(doc);
}

MujocoModel load_mujoco_text(const std::string& text, const std::string& source) {
  // In-memory file: mjVFS holds fixed arrays of about 2 MB, so keep it off the stack.
  constexpr const char* kVfsName = "oracle_model.urdf";
  struct VfsDeleter {
    void operator()(mjVFS* v) const {
      mj_deleteVFS(v);
      delete v;
    }
  };
  std::unique_ptr<mjVFS, VfsDeleter> vfs(new mjVFS);
  mj_defaultVFS(vfs.get());
  if (mj_makeEmptyFileVFS(vfs.get(), kVfsName, static_cast<int>(text.size())) != 0) {
    fail(source, "cannot create the MuJoCo in-memory file");
  }
  const int index = mj_findFileVFS(vfs.get(), kVfsName);
  if (index < 0) fail(source, "MuJoCo in-memory file not found");
  std::memcpy(vfs->filedata[index], text.data(), text.size());

  char error[1024] = "";
  MujocoModel m(mj_loadXML(kVfsName, vfs.get(), error, sizeof error));
  if (!m) fail(source, std::string("MuJoCo cannot load it: ") + error);
  return m;
}

MujocoModel load_mujoco_model(const std::string& urdf_path) {
  return load_mujoco_text(mujoco_urdf(read_text_file(urdf_path), urdf_path), urdf_path);
}

MujocoLayout mujoco_layout(const mjModel* m) {
  if (m->nq != model::kNq || m->nv != model::kNv) {
    throw std::runtime_error("MuJoCo model: nq = " + std::to_string(m->nq) +
                             ", nv = " + std::to_string(m->nv) + ", expected " +
                             std::to_string(model::kNq) + " and " + std::to_string(model::kNv));
  }
  MujocoLayout layout;
  const int free = mj_name2id(m, mjOBJ_JOINT, kMujocoFreeJoint);
  if (free < 0 || m->jnt_type[free] != mjJNT_FREE) {
    throw std::runtime_error(std::string("MuJoCo model: no free joint ") + kMujocoFreeJoint);
  }
  layout.free_qpos = m->jnt_qposadr[free];
  layout.free_dof = m->jnt_dofadr[free];
  for (int j = 0; j < model::kNumJoints; ++j) {
    const int id = mj_name2id(m, mjOBJ_JOINT, model::kJointNames[j]);
    if (id < 0 || m->jnt_type[id] != mjJNT_HINGE) {
      throw std::runtime_error(std::string("MuJoCo model: no hinge joint ") +
                               model::kJointNames[j]);
    }
    layout.qpos[static_cast<std::size_t>(j)] = m->jnt_qposadr[id];
    layout.dof[static_cast<std::size_t>(j)] = m->jnt_dofadr[id];
  }
  return layout;
}

VelocityMap velocity_map(const MujocoLayout& layout, const model::ConfigVector& q) {
  const Eigen::Matrix3d R_WB = Eigen::Quaterniond(q[6], q[3], q[4], q[5]).toRotationMatrix();
  VelocityMap T = VelocityMap::Zero();
  T.block<3, 3>(layout.free_dof, 0).setIdentity();
  T.block<3, 3>(layout.free_dof + 3, 3) = R_WB.transpose();
  for (int j = 0; j < model::kNumJoints; ++j)
    T(layout.dof[static_cast<std::size_t>(j)], 6 + j) = 1.0;
  return T;
}

void to_mujoco_state(const MujocoLayout& layout, const model::ConfigVector& q,
                     const model::VelocityVector& v, mjData* d) {
  mjtNum* qpos = d->qpos + layout.free_qpos;
  for (int i = 0; i < 3; ++i) qpos[i] = q[i];
  qpos[3] = q[6];  // w
  qpos[4] = q[3];
  qpos[5] = q[4];
  qpos[6] = q[5];
  for (int j = 0; j < model::kNumJoints; ++j)
    d->qpos[layout.qpos[static_cast<std::size_t>(j)]] = q[7 + j];
  Eigen::Map<model::VelocityVector>(d->qvel) = velocity_map(layout, q) * v;
}

VelocityMap mujoco_mass_matrix(const mjModel* m, const mjData* d) {
  Eigen::Matrix<double, model::kNv, model::kNv, Eigen::RowMajor> M;
  mj_fullM(m, M.data(), d->qM);
  return M;
}

}  // namespace icub::testing
