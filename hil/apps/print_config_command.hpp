// `icub-controller print-config [--config FILE]`: writes the
// effective robot configuration as YAML (hil/runtime/robot_config.hpp): the file's values, or the
// defaults, every field with its unit and rule as a comment. What it prints reads back to the
// same configuration, so its output is a starting point for a robot's own file. Exit status: 0,
// or 2 for a bad file (the error names the file, line and field).
#pragma once

#include <iosfwd>
#include <string>

namespace icub::hil {

struct PrintConfigOptions {
  std::string config_path;  // empty: the defaults (hil/runtime/robot.yaml's values)
};

[[nodiscard]] int print_config_command(const PrintConfigOptions& options, std::ostream& out,
                                       std::ostream& err);

}  // namespace icub::hil
