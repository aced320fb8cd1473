// icub-model-gen: reads a URDF, keeps the controlled joints, locks the others, lumps every fixed
// or locked link into its body, and writes the constexpr model header (and optionally the
// reduced URDF). Any inconsistency stops with "error: <file>: <element>: ..." and exit code 1;
// outputs are written atomically, so a failed run leaves no partial file.

// CLI11 2.1's inline code trips GCC 12's -Wnull-dereference (a false positive, reported at -O2
// inside libstdc++'s basic_string); silence it for the third-party header only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnull-dereference"
#include <CLI/CLI.hpp>
#pragma GCC diagnostic pop

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include "model/gen/reduce_tree.hpp"
#include "model/gen/sha256.hpp"
#include "model/gen/text_output.hpp"
#include "model/gen/write_header.hpp"
#include "model/gen/write_urdf.hpp"

namespace gen = icub::model::gen;

namespace {

// The 23 joints of the iCub balancing controllers, in their usual order.
const std::vector<std::string> kDefaultJoints = {
    "torso_pitch",    "torso_roll",    "torso_yaw",        "l_shoulder_pitch", "l_shoulder_roll",
    "l_shoulder_yaw", "l_elbow",       "r_shoulder_pitch", "r_shoulder_roll",  "r_shoulder_yaw",
    "r_elbow",        "l_hip_pitch",   "l_hip_roll",       "l_hip_yaw",        "l_knee",
    "l_ankle_pitch",  "l_ankle_roll",  "r_hip_pitch",      "r_hip_roll",       "r_hip_yaw",
    "r_knee",         "r_ankle_pitch", "r_ankle_roll"};

const std::vector<std::string> kDefaultFrames = {"l_sole",    "r_sole",    "l_foot_ft",
                                                 "r_foot_ft", "l_leg_ft",  "r_leg_ft",
                                                 "imu_frame", "root_link", "chest"};

// The six-axis F/T sensors of the iCub legs (fixed joints).
const std::vector<std::string> kDefaultFtSensors = {"l_foot_ft_sensor", "r_foot_ft_sensor",
                                                    "l_leg_ft_sensor", "r_leg_ft_sensor"};

// The inertia the source gives small links for Gazebo's stability: diag(0.01, 0.01, 0.01).
const char* const kDefaultPlaceholderInertia = "0.01";

// An error whose message is complete ("<file>: ..." or "--option ...").
struct Failure {
  std::string message;
};

// Collects urdfdom's console_bridge messages so that they can be reported with the file name.
class CaptureLog : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char* /*filename*/,
           int /*line*/) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) {
      messages.emplace_back(level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR, text);
    }
  }
  std::vector<std::pair<bool, std::string>> messages;  // (is error, text)
};

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Failure{path + ": cannot open: " + std::strerror(errno)};
  std::ostringstream bytes;
  bytes << in.rdbuf();
  if (in.bad()) throw Failure{path + ": read failed"};
  return bytes.str();
}

// Joint names from a file: separated by commas or white space; '#' starts a comment.
std::vector<std::string> read_joint_list(const std::string& path) {
  std::istringstream lines(read_file(path));
  std::vector<std::string> names;
  std::string line;
  while (std::getline(lines, line)) {
    line = line.substr(0, line.find('#'));
    for (char& c : line) {
      if (c == ',') c = ' ';
    }
    std::istringstream words(line);
    std::string word;
    while (words >> word) names.push_back(word);
  }
  if (names.empty()) throw Failure{path + ": no joint names in the joints file"};
  return names;
}

std::pair<std::string, double> parse_lock(const std::string& arg) {
  const std::size_t eq = arg.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw Failure{"--lock '" + arg + "': expected name=value (value in rad, or m for prismatic)"};
  }
  const std::string name = arg.substr(0, eq);
  const std::string text = arg.substr(eq + 1);
  errno = 0;
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE ||
      !std::isfinite(value)) {
    throw Failure{"--lock '" + arg + "': value '" + text + "' is not a finite number"};
  }
  return {name, value};
}

double parse_placeholder_inertia(const std::string& text) {
  errno = 0;
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE ||
      !std::isfinite(value) || value < 0.0) {
    throw Failure{"--placeholder-inertia '" + text +
                  "': expected a finite number >= 0 (kg m^2; 0 disables)"};
  }
  return value;
}

urdf::ModelInterfaceSharedPtr parse_urdf(const std::string& path, const std::string& xml,
                                         std::vector<std::string>& warnings) {
  CaptureLog capture;
  console_bridge::useOutputHandler(&capture);
  urdf::ModelInterfaceSharedPtr model;
  std::string exception_text;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    exception_text = e.what();
  }
  console_bridge::restorePreviousOutputHandler();
  std::string errors;
  for (const auto& [is_error, text] : capture.messages) {
    if (is_error) {
      errors += (errors.empty() ? "" : "; ") + text;
    } else {
      warnings.push_back("urdfdom: " + text);
    }
  }
  if (!exception_text.empty()) errors += (errors.empty() ? "" : "; ") + exception_text;
  if (!model) {
    throw Failure{
        path + ": cannot parse URDF: " + (errors.empty() ? std::string("unknown error") : errors)};
  }
  return model;
}

[[nodiscard]] int run(int argc, char** argv) {
  CLI::App app{
      "icub-model-gen: reduce a URDF to its controlled joints and write the constexpr model header "
      "(model/model_description.hpp types) and, optionally, the reduced URDF."};
  std::string urdf_path;
  std::vector<std::string> joints;
  std::string joints_file;
  std::vector<std::string> lock_args;
  std::vector<std::string> frames = kDefaultFrames;
  std::vector<std::string> ft_sensors = kDefaultFtSensors;
  std::string placeholder_text = kDefaultPlaceholderInertia;
  std::string header_path;
  std::string reduced_urdf_path;
  std::string source_name;
  app.add_option("--urdf", urdf_path, "input URDF")->required();
  auto* joints_opt =
      app.add_option("--joints", joints,
                     "controlled joints, comma-separated, parents first (default: the "
                     "23 iCub balancing joints)")
          ->delimiter(',');
  auto* joints_file_opt =
      app.add_option("--joints-file", joints_file,
                     "file listing the controlled joints (commas or white space; # comments)");
  joints_opt->excludes(joints_file_opt);
  app.add_option(
         "--lock", lock_args,
         "name=value: lock this non-controlled joint at value (rad, or m); others lock at 0")
      ->delimiter(',');
  app.add_option("--frames", frames, "frame links, comma-separated")
      ->delimiter(',')
      ->capture_default_str();
  app.add_option("--ft-sensors", ft_sensors,
                 "F/T sensor fixed joints, comma-separated ('' for none)")
      ->delimiter(',')
      ->capture_default_str();
  app.add_option("--placeholder-inertia", placeholder_text,
                 "list the links whose inertia diagonal is exactly this value (kg m^2) as "
                 "placeholders; 0 disables")
      ->capture_default_str();
  app.add_option("--header", header_path, "output C++ header")->required();
  app.add_option("--reduced-urdf", reduced_urdf_path, "output reduced URDF");
  app.add_option("--source-name", source_name,
                 "source name recorded in the outputs (default: file name of --urdf)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  std::vector<std::string> warnings;
  try {
    gen::ReductionSpec spec;
    if (!joints_file.empty()) {
      spec.joints = read_joint_list(joints_file);
    } else if (joints_opt->count() > 0) {
      spec.joints = joints;
    } else {
      spec.joints = kDefaultJoints;
    }
    for (const std::string& name : spec.joints) {
      if (name.empty()) throw Failure{"--joints: empty joint name in the list"};
    }
    for (const std::string& arg : lock_args) spec.locks.push_back(parse_lock(arg));
    spec.frames = frames;
    // "--ft-sensors ''" means none.
    if (ft_sensors.size() == 1 && ft_sensors[0].empty()) ft_sensors.clear();
    for (const std::string& name : ft_sensors) {
      if (name.empty()) throw Failure{"--ft-sensors: empty joint name in the list"};
    }
    spec.ft_sensors = ft_sensors;
    spec.placeholder_inertia = parse_placeholder_inertia(placeholder_text);

    const std::string bytes = read_file(urdf_path);
    const gen::Provenance source{
        source_name.empty() ? std::filesystem::path(urdf_path).filename().string() : source_name,
        gen::sha256_hex(bytes)};
    const urdf::ModelInterfaceSharedPtr model = parse_urdf(urdf_path, bytes, warnings);

    gen::ReducedModel reduced;
    try {
      reduced = gen::reduce_tree(*model, spec);
    } catch (const gen::GenError& e) {
      throw Failure{urdf_path + ": " + e.what()};
    }
    for (const std::string& w : reduced.warnings) warnings.push_back(w);

    std::vector<std::pair<std::string, std::string>> outputs;
    outputs.emplace_back(header_path, gen::header_text(reduced, source));
    if (!reduced_urdf_path.empty()) {
      // Names the reduced URDF adds must not clash with the joints it keeps.
      for (const gen::ReducedFrame& f : reduced.frames) {
        if (f.is_body) continue;
        const std::string joint = gen::frame_joint_name(f.name);
        for (const gen::ReducedBody& b : reduced.bodies) {
          if (b.joint_name == joint) {
            throw Failure{urdf_path + ": frame '" + f.name + "': reduced-URDF joint name '" +
                          joint + "' clashes with a controlled joint"};
          }
        }
      }
      outputs.emplace_back(reduced_urdf_path, gen::reduced_urdf_text(reduced, source));
    }
    for (const std::string& w : warnings)
      std::cerr << "warning: " << urdf_path << ": " << w << "\n";
    try {
      gen::write_files_atomically(outputs);
    } catch (const std::runtime_error& e) {
      throw Failure{e.what()};
    }

    double lumped = 0.0;
    for (const gen::ReducedBody& b : reduced.bodies) lumped += b.mass;
    char summary[256];
    std::snprintf(
        summary, sizeof summary,
        "icub-model-gen: %s: %zu joints, %zu bodies, %zu frames, %zu locked joints, %zu F/T "
        "sensors, %zu placeholder inertias, mass %.6f kg\n",
        source.source_name.c_str(), reduced.bodies.size() - 1, reduced.bodies.size(),
        reduced.frames.size(), reduced.locked.size(), reduced.ft_sensors.size(),
        reduced.placeholders.size(), lumped);
    std::cout << summary;
    return 0;
  } catch (const Failure& f) {
    for (const std::string& w : warnings)
      std::cerr << "warning: " << urdf_path << ": " << w << "\n";
    std::cerr << "error: " << f.message << "\n";
    return 1;
  }
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
}
