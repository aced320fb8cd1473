#include "model/gen/write_urdf.hpp"

#include <sstream>

namespace icub::model::gen {
namespace {

std::string n(double v) { return format_number(v); }

std::string triple(double a, double b, double c) { return n(a) + " " + n(b) + " " + n(c); }

// Built by appending: GCC 12 gives a false -Wrestrict on "literal" + std::string&& at -O3.
std::string origin(const Transform& X) {
  const Vec3 rpy = matrix_to_rpy(X.R);
  std::string s = "<origin xyz=\"";
  s += triple(X.p.x, X.p.y, X.p.z);
  s += "\" rpy=\"";
  s += triple(rpy.x, rpy.y, rpy.z);
  s += "\"/>";
  return s;
}

std::string attr(const std::string& text) {
  std::string s = "\"";
  s += xml_attribute(text);
  s += "\"";
  return s;
}

}  // namespace

std::string frame_joint_name(const std::string& frame) { return frame + "_fixed_joint"; }

std::string reduced_urdf_text(const ReducedModel& model, const Provenance& source) {
  std::ostringstream o;
  o << "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<!--\n";
  for (const std::string& line : provenance_notice(source))
    o << "  " << xml_comment_text(line) << "\n";
  o << "-->\n";
  o << "<robot name=" << attr(model.robot_name) << ">\n";
  for (std::size_t b = 0; b < model.bodies.size(); ++b) {
    const ReducedBody& body = model.bodies[b];
    o << "  <!-- body " << b << ": " << xml_comment_text(body.name) << ", " << body.links.size()
      << (body.links.size() == 1 ? " link" : " links") << " lumped -->\n";
    const auto& I = body.inertia;
    const bool empty = body.mass == 0.0 && I[0] == 0.0 && I[1] == 0.0 && I[2] == 0.0 &&
                       I[3] == 0.0 && I[4] == 0.0 && I[5] == 0.0;
    if (empty) {
      o << "  <link name=" << attr(body.name) << "/>\n";
    } else {
      o << "  <link name=" << attr(body.name) << ">\n"
        << "    <inertial>\n"
        << "      <origin xyz=\"" << triple(body.com.x, body.com.y, body.com.z)
        << "\" rpy=\"0 0 0\"/>\n"
        << "      <mass value=\"" << n(body.mass) << "\"/>\n"
        << "      <inertia ixx=\"" << n(I[0]) << "\" ixy=\"" << n(I[1]) << "\" ixz=\"" << n(I[2])
        << "\" iyy=\"" << n(I[3]) << "\" iyz=\"" << n(I[4]) << "\" izz=\"" << n(I[5]) << "\"/>\n"
        << "    </inertial>\n"
        << "  </link>\n";
    }
    if (b == 0) continue;
    const ReducedBody& parent = model.bodies[static_cast<std::size_t>(body.parent)];
    const JointLimits& l = body.limits;
    o << "  <joint name=" << attr(body.joint_name) << " type=\""
      << (body.continuous ? "continuous" : "revolute") << "\">\n"
      << "    " << origin(body.X_PJ) << "\n"
      << "    <parent link=" << attr(parent.name) << "/>\n"
      << "    <child link=" << attr(body.name) << "/>\n"
      << "    <axis xyz=\"" << triple(body.axis.x, body.axis.y, body.axis.z) << "\"/>\n";
    if (!body.continuous) {
      o << "    <limit lower=\"" << n(l.lower) << "\" upper=\"" << n(l.upper) << "\" effort=\""
        << n(l.effort) << "\" velocity=\"" << n(l.velocity) << "\"/>\n";
    } else if (body.has_limit_tag) {
      o << "    <limit effort=\"" << n(l.effort) << "\" velocity=\"" << n(l.velocity) << "\"/>\n";
    }
    o << "    <dynamics damping=\"" << n(l.damping) << "\" friction=\"" << n(l.friction) << "\"/>\n"
      << "  </joint>\n";
  }
  for (const ReducedFrame& f : model.frames) {
    if (f.is_body) continue;
    o << "  <!-- frame " << xml_comment_text(f.name) << " -->\n";
    o << "  <link name=" << attr(f.name) << "/>\n"
      << "  <joint name=" << attr(frame_joint_name(f.name)) << " type=\"fixed\">\n"
      << "    " << origin(f.X_BF) << "\n"
      << "    <parent link=" << attr(model.bodies[static_cast<std::size_t>(f.body)].name) << "/>\n"
      << "    <child link=" << attr(f.name) << "/>\n"
      << "  </joint>\n";
  }
  o << "</robot>\n";
  return o.str();
}

}  // namespace icub::model::gen
