#include "model/gen/write_header.hpp"

#include <cstdio>
#include <sstream>

namespace icub::model::gen {
namespace {

std::string d(double v) { return format_cpp_double(v); }

// Built by appending: GCC 12 gives a false -Wrestrict on "literal" + std::string&& at -O3.
std::string vec(const Vec3& v) {
  std::string s = "{";
  s += d(v.x);
  s += ", ";
  s += d(v.y);
  s += ", ";
  s += d(v.z);
  s += "}";
  return s;
}

std::string mask(std::uint32_t bits) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%08xu", static_cast<unsigned>(bits));
  return buf;
}

// Inertia {xx, xy, xz, yy, yz, zz} initialiser over three lines.
std::string inertia(const std::array<double, 6>& I, const std::string& indent) {
  std::string s = "{";
  s += d(I[0]) + ", " + d(I[1]) + ", " + d(I[2]) + ",\n";
  s += indent + " " + d(I[3]) + ", " + d(I[4]) + ",\n";
  s += indent + " " + d(I[5]) + "}";
  return s;
}

// RawTransform initialiser over several lines, each continuation indented by `indent`.
std::string transform(const Transform& X, const std::string& indent) {
  const auto& m = X.R.m;
  std::string s = "{{";
  s += d(m[0]) + ", " + d(m[1]) + ", " + d(m[2]) + ",\n";
  s += indent + "  " + d(m[3]) + ", " + d(m[4]) + ", " + d(m[5]) + ",\n";
  s += indent + "  " + d(m[6]) + ", " + d(m[7]) + ", " + d(m[8]) + "},\n";
  s += indent + " " + vec(X.p) + "}";
  return s;
}

}  // namespace

std::string header_text(const ReducedModel& model, const Provenance& source) {
  std::ostringstream o;
  for (const std::string& line : provenance_notice(source)) o << "// " << line << "\n";
  o << "//\n"
       "// Units: SI (m, kg, kg m^2, rad, N m, rad/s). Transforms X_AB give frame B in frame A,\n"
       "// rotations row-major. Continuous joints have position limits -/+1e300 (no limit), and\n"
       "// effort and velocity limits 1e300 when the URDF gives no <limit>.\n"
       "#pragma once\n"
       "\n"
       "#include \"model/model_description.hpp\"\n"
       "\n"
       "// clang-format off\n"
       "namespace icub::model::generated {\n"
       "\n";
  const std::size_t nj = model.bodies.size() - 1;
  o << "inline constexpr char kRobotName[] = " << cpp_string_literal(model.robot_name) << ";\n";
  o << "inline constexpr char kSourceName[] = " << cpp_string_literal(source.source_name) << ";\n";
  o << "inline constexpr char kSourceSha256[] = " << cpp_string_literal(source.sha256) << ";\n";
  o << "inline constexpr int kNumJoints = " << nj << ";\n";
  o << "inline constexpr int kNumBodies = " << model.bodies.size() << ";\n";
  o << "inline constexpr int kNumFrames = " << model.frames.size() << ";\n";
  o << "inline constexpr int kNumLockedJoints = " << model.locked.size() << ";\n";
  o << "inline constexpr int kNumFtSensors = " << model.ft_sensors.size() << ";\n";
  o << "inline constexpr int kNumPlaceholderLinks = " << model.placeholders.size() << ";\n\n";

  o << "// Controlled joints, in generalised-coordinate order; joint i moves body i + 1.\n";
  o << "inline constexpr const char* kJointNames[kNumJoints > 0 ? kNumJoints : 1] = {\n";
  if (nj == 0) o << "    \"\",\n";
  for (std::size_t k = 0; k < nj; ++k)
    o << "    " << cpp_string_literal(model.bodies[k + 1].joint_name) << ",\n";
  o << "};\n\n";

  o << "// Bodies, parents first: {name, joint_name, parent, X_PJ {R, p}, axis_J, mass, p_BCom,\n"
       "// I_Com {xx, xy, xz, yy, yz, zz}}.\n";
  o << "inline constexpr RawBody kBodies[kNumBodies] = {\n";
  const std::string indent = "     ";
  for (std::size_t b = 0; b < model.bodies.size(); ++b) {
    const ReducedBody& body = model.bodies[b];
    o << "    // " << b << ": " << body.name;
    if (!body.joint_name.empty()) o << " (joint " << body.joint_name << ")";
    o << ", " << body.links.size() << (body.links.size() == 1 ? " link" : " links") << " lumped\n";
    o << "    {" << cpp_string_literal(body.name) << ", " << cpp_string_literal(body.joint_name)
      << ", " << body.parent << ",\n";
    o << indent << transform(body.X_PJ, indent) << ",\n";
    o << indent << vec(body.axis) << ",\n";
    o << indent << d(body.mass) << ",\n";
    o << indent << vec(body.com) << ",\n";
    o << indent << inertia(body.inertia, indent) << "},\n";
  }
  o << "};\n\n";

  o << "// Joint limits: {lower, upper, effort, velocity, damping, friction}.\n";
  o << "inline constexpr RawJointLimits kJointLimits[kNumJoints > 0 ? kNumJoints : 1] = {\n";
  if (nj == 0) o << "    {0.0, 0.0, 0.0, 0.0, 0.0, 0.0},\n";
  for (std::size_t k = 0; k < nj; ++k) {
    const ReducedBody& body = model.bodies[k + 1];
    const JointLimits& l = body.limits;
    o << "    {" << d(l.lower) << ", " << d(l.upper) << ", " << d(l.effort) << ", " << d(l.velocity)
      << ", " << d(l.damping) << ", " << d(l.friction) << "},  // " << body.joint_name
      << (body.continuous ? " (continuous)" : "") << "\n";
  }
  o << "};\n\n";

  o << "// Frames of interest: {name, body, X_BF {R, p}}.\n";
  o << "inline constexpr RawFrame kFrames[kNumFrames > 0 ? kNumFrames : 1] = {\n";
  if (model.frames.empty())
    o << "    {\"\", 0, {{1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0}, {0.0, 0.0, 0.0}}},\n";
  for (const ReducedFrame& f : model.frames) {
    o << "    // " << f.name << " on body " << f.body << " ("
      << model.bodies[static_cast<std::size_t>(f.body)].name << ")\n";
    o << "    {" << cpp_string_literal(f.name) << ", " << f.body << ",\n";
    o << indent << transform(f.X_BF, indent) << "},\n";
  }
  o << "};\n\n";

  o << "// Movable URDF joints not controlled, locked at these values (rad or m), by name.\n";
  o << "inline constexpr RawLockedJoint kLockedJoints[kNumLockedJoints > 0 ? kNumLockedJoints : 1] "
       "= {\n";
  if (model.locked.empty()) o << "    {\"\", 0.0},\n";
  for (const LockedJoint& l : model.locked) {
    o << "    {" << cpp_string_literal(l.name) << ", " << d(l.value) << "},\n";
  }
  o << "};\n\n";

  o << "// F/T sensors (fixed joints inside a body), in --ft-sensors order: {name, frame_link,\n"
       "// body, X_BS {R, p}, mass, p_SCom, I_Com {xx, xy, xz, yy, yz, zz}, child_bodies}. The\n"
       "// sensor frame S is frame_link's frame. mass, p_SCom and I_Com (S axes) lump the body's\n"
       "// links on the child side of the sensor; child_bodies has bit b set for each body b\n"
       "// hanging below it.\n";
  o << "inline constexpr RawFtSensor kFtSensors[kNumFtSensors > 0 ? kNumFtSensors : 1] = {\n";
  if (model.ft_sensors.empty()) {
    o << "    {\"\", \"\", 0, {{1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0}, {0.0, 0.0, 0.0}},\n"
         "     0.0, {0.0, 0.0, 0.0}, {0.0, 0.0, 0.0, 0.0, 0.0, 0.0}, 0x00000000u},\n";
  }
  for (const FtSensor& s : model.ft_sensors) {
    o << "    // " << s.name << " on body " << s.body << " ("
      << model.bodies[static_cast<std::size_t>(s.body)].name << "), " << s.links.size()
      << (s.links.size() == 1 ? " link" : " links") << " on the child side; bodies below:";
    if (s.child_bodies == 0) o << " none";
    for (std::size_t b = 0; b < model.bodies.size() && b < 32; ++b) {
      if ((s.child_bodies >> b) & 1u) o << " " << b;
    }
    o << "\n";
    o << "    {" << cpp_string_literal(s.name) << ", " << cpp_string_literal(s.frame_link) << ", "
      << s.body << ",\n";
    o << indent << transform(s.X_BS, indent) << ",\n";
    o << indent << d(s.mass) << ",\n";
    o << indent << vec(s.com) << ",\n";
    o << indent << inertia(s.inertia, indent) << ",\n";
    o << indent << mask(s.child_bodies) << "},\n";
  }
  o << "};\n\n";

  o << "// Links whose <inertia> diagonal ixx = iyy = izz is exactly the placeholder value\n"
       "// (--placeholder-inertia), by name: {link, body, mass, p_BCom, I_diag}. The isotropic\n"
       "// I_diag * E of each is part of its body's inertia; its products of inertia, if any, are\n"
       "// not part of the placeholder.\n";
  o << "inline constexpr RawPlaceholderLink\n"
       "    kPlaceholderLinks[kNumPlaceholderLinks > 0 ? kNumPlaceholderLinks : 1] = {\n";
  if (model.placeholders.empty()) o << "    {\"\", 0, 0.0, {0.0, 0.0, 0.0}, 0.0},\n";
  for (const PlaceholderLink& p : model.placeholders) {
    o << "    // " << p.link << " on body " << p.body << " ("
      << model.bodies[static_cast<std::size_t>(p.body)].name << ")\n";
    o << "    {" << cpp_string_literal(p.link) << ", " << p.body << ", " << d(p.mass) << ",\n";
    o << indent << vec(p.com) << ", " << d(p.I_diag) << "},\n";
  }
  o << "};\n\n";
  o << "}  // namespace icub::model::generated\n"
       "// clang-format on\n";
  return o.str();
}

}  // namespace icub::model::gen
