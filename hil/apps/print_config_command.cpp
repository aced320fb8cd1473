#include "hil/apps/print_config_command.hpp"

#include <exception>
#include <ostream>

#include "hil/runtime/robot_config.hpp"

namespace icub::hil {

int print_config_command(const PrintConfigOptions& options, std::ostream& out, std::ostream& err) {
  RobotConfig config;
  try {
    config = options.config_path.empty() ? default_robot_config()
                                         : load_robot_config(options.config_path);
  } catch (const std::exception& e) {
    err << "icub-controller print-config: error: " << e.what() << '\n';
    return 2;
  }
  out << "# The robot configuration (hil/runtime/robot_config.hpp, docs/DEPLOYMENT.md)"
      << (options.config_path.empty() ? ": the defaults" : " from " + options.config_path) << ".\n"
      << write_robot_config(config);
  return 0;
}

}  // namespace icub::hil
