// The robot configuration file: one YAML file with every setting a deployment makes, read and
// written through the structs' field lists (control/config_fields.hpp,
// firmware_if/config_yaml.hpp):
//
//   controller:   control::ControllerConfig, every field (control/controller_config.hpp)
//   startup:      ControllerNodeConfig (hil/runtime/controller_node.hpp):
//     interface:  the boards' start-up (firmware_if::StartupConfig)
//     crane:      the crane start-up (CraneStartupConfig, its F/T calibration included)
//     safe_stop_switch_delay_s, safe_stop_hold_speed_radps: the safe stop's switch to position hold
//   runner:       RunnerConfig (hil/runtime/realtime_runner.hpp): realtime (priority, cpu,
//                 memory), overrun (policy, limits), duration, support, the log files
//
// hil/runtime/robot.yaml holds the defaults (default_robot_config()); `icub-controller
// print-config` writes the effective configuration. docs/DEPLOYMENT.md describes every section.
// Keys a file leaves out keep the defaults. Configure time only: allocates, throws
// std::runtime_error naming the file, the line and the field.
#pragma once

#include <string>

#include "control/controller_config.hpp"
#include "hil/runtime/controller_node.hpp"
#include "hil/runtime/realtime_runner.hpp"

namespace icub::hil {

struct RobotConfig {
  control::ControllerConfig controller;
  ControllerNodeConfig startup;
  RunnerConfig runner;  // its period comes from controller.period_s
};

template <class V>
void visit(V& v, RobotConfig& c) {
  v.section("controller", c.controller);
  v.section("startup", c.startup);
  v.section("runner", c.runner);
}

// The robot's defaults: the controller's own with a 2 s activation gain ramp, the crane start-up,
// the strict overrun policy (2 consecutive overruns, a 0.9 ms hard deadline), SCHED_FIFO 80, a
// state row every 10 periods.
RobotConfig default_robot_config();

// Reads a robot configuration over `base` (absent keys keep base's values) and checks it as the
// controller and the crane start-up will (the rules relating fields too). source names the text
// in messages.
RobotConfig parse_robot_config(const std::string& yaml_text, const std::string& source,
                               const RobotConfig& base = default_robot_config());
RobotConfig load_robot_config(const std::string& path,
                              const RobotConfig& base = default_robot_config());

// Every field as YAML, with units and rules as comments; reads back to the same values.
std::string write_robot_config(const RobotConfig& config);

}  // namespace icub::hil
