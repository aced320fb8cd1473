#include "hil/runtime/robot_config.hpp"

#include <stdexcept>
#include <string>

#include "control/controller.hpp"
#include "firmware_if/config_yaml.hpp"
#include "model/model.hpp"

namespace icub::hil {
namespace {

// The rules relating fields, as the controller and the node check them; their messages start
// with the field ("controller.step.touchdown_capture_s: expected ..."), to which the file and
// its line are added.
void check_relations(const RobotConfig& c, const std::string& source, const YAML::Node& doc) {
  try {
    const control::Controller controller(model::icub_model(), c.controller);
    check_controller_node_config(c.startup, model::icub_model());
    config::require(
        static_cast<double>(c.runner.overrun.hard_deadline_ns) < c.controller.period_s * 1e9,
        "runner.overrun.hard_deadline_ns", "< controller.period_s (ns; 0: none)");
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    const std::string field = what.substr(0, what.find(':'));
    const int line = yaml::line_of(doc, field);
    throw std::runtime_error(source + (line > 0 ? ":" + std::to_string(line) : "") + ": " + what);
  }
}

}  // namespace

RobotConfig default_robot_config() {
  RobotConfig c;
  c.controller.gain_ramp_s = 2.0;
  c.startup.crane.enabled = true;
  c.runner.realtime.priority = 80;
  c.runner.overrun.policy = OverrunPolicy::kStrict;
  c.runner.overrun.max_consecutive_overruns = 2;
  c.runner.overrun.hard_deadline_ns = 900'000;
  c.runner.csv_every = 10;
  return c;
}

RobotConfig parse_robot_config(const std::string& yaml_text, const std::string& source,
                               const RobotConfig& base) {
  RobotConfig c = base;
  const std::string sections = "a map with the sections " + yaml::join(yaml::field_keys(c));
  const YAML::Node doc = yaml::load_document(yaml_text, source, sections);
  yaml::read_fields(source, doc, "", c);
  check_relations(c, source, doc);
  return c;
}

RobotConfig load_robot_config(const std::string& path, const RobotConfig& base) {
  return parse_robot_config(
      yaml::read_text_file(path, "robot configuration file (YAML, hil/runtime/robot.yaml)"), path,
      base);
}

std::string write_robot_config(const RobotConfig& config) {
  std::string out;
  RobotConfig c = config;
  yaml::FieldWriter w(out, 0);
  visit(w, c);
  return out;
}

}  // namespace icub::hil
