// The robot configuration file (hil/runtime/robot_config.hpp) through its field lists: the
// defaults and a non-default configuration written and read back equal field by field; the
// shipped hil/runtime/robot.yaml holds the defaults; every controller field, set alone in a file
// to a valid non-default value, reaches the running control::Controller (its config()) with
// nothing else changed, and every startup and runner field reaches the configuration read; bad
// files (unknown key, duplicate key, wrong type, NaN, out of range, empty, a directory) are
// refused naming the file, the line and the field.
#include "hil/runtime/robot_config.hpp"

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "control/controller.hpp"
#include "firmware_if/config_yaml.hpp"
#include "model/model.hpp"

namespace icub::hil {
namespace {

// One leaf of a field list: its dotted path, kind, rule and value as the writer spells it.
struct Leaf {
  enum Kind { kNumber, kInteger, kFlag, kChoice, kNumbers, kText } kind;
  std::string path;
  std::string value;
  config::Range range;
  config::IntRange int_range;
  std::vector<std::string> options;  // kChoice
  std::vector<double> numbers;       // kNumbers
};

class Flattener {
 public:
  std::vector<Leaf> leaves;

  void number(const char* key, const double& x, const char*, const config::Range& r) {
    Leaf l{Leaf::kNumber, path(key), yaml::format_number(x), r, {}, {}, {}};
    leaves.push_back(l);
  }
  template <class T>
  void integer(const char* key, const T& x, const char*, const config::IntRange& r) {
    leaves.push_back({Leaf::kInteger, path(key), std::to_string(x), {}, r, {}, {}});
  }
  void flag(const char* key, const bool& x, const char*) {
    leaves.push_back({Leaf::kFlag, path(key), x ? "true" : "false", {}, {}, {}, {}});
  }
  template <class E>
  void choice(const char* key, const E& x, std::initializer_list<config::Option<E>> options,
              const char*) {
    Leaf l{Leaf::kChoice, path(key), "?", {}, {}, {}, {}};
    for (const auto& o : options) {
      l.options.emplace_back(o.name);
      if (o.value == x) l.value = o.name;
    }
    leaves.push_back(l);
  }
  template <class Vec>
  void numbers(const char* key, const Vec& x, const char*, const config::Range& r) {
    Leaf l{Leaf::kNumbers, path(key), "[", r, {}, {}, {}};
    for (decltype(x.size()) i = 0; i < x.size(); ++i) {
      l.value += (i > 0 ? ", " : "") + yaml::format_number(x[i]);
      l.numbers.push_back(x[i]);
    }
    l.value += "]";
    leaves.push_back(l);
  }
  void text(const char* key, const std::string& x, const char*) {
    leaves.push_back({Leaf::kText, path(key), yaml::quoted(x), {}, {}, {}, {}});
  }
  template <class S>
  void section(const char* key, S& s) {
    const std::string saved = prefix_;
    prefix_ = path(key);
    visit(*this, s);
    prefix_ = saved;
  }

 private:
  std::string path(const char* key) const { return prefix_.empty() ? key : prefix_ + "." + key; }
  std::string prefix_;
};

template <class S>
std::vector<Leaf> flatten(const S& s, const std::string& prefix) {
  Flattener f;
  S copy = s;
  f.section(prefix.c_str(), copy);
  return f.leaves;
}

std::vector<Leaf> flatten(const RobotConfig& c) {
  Flattener f;
  RobotConfig copy = c;
  visit(f, copy);
  return f.leaves;
}

std::map<std::string, std::string> values(const std::vector<Leaf>& leaves) {
  std::map<std::string, std::string> m;
  for (const Leaf& l : leaves) m[l.path] = l.value;
  return m;
}

void expect_equal_field_by_field(const RobotConfig& a, const RobotConfig& b) {
  const std::vector<Leaf> la = flatten(a), lb = flatten(b);
  ASSERT_EQ(la.size(), lb.size());
  for (std::size_t i = 0; i < la.size(); ++i) {
    EXPECT_EQ(la[i].path, lb[i].path);
    EXPECT_EQ(la[i].value, lb[i].value) << la[i].path;
  }
}

// The YAML that sets one dotted path to a value's text ("a.b.c" -> a:\n  b:\n    c: v).
std::string yaml_setting(const std::string& dotted, const std::string& value) {
  std::string out, indent;
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = dotted.find('.', start);
    if (dot == std::string::npos) {
      out += indent + dotted.substr(start) + ": " + value + "\n";
      return out;
    }
    out += indent + dotted.substr(start, dot - start) + ":\n";
    indent += "  ";
    start = dot + 1;
  }
}

// Valid values to try for a leaf, none equal to its current one (the first the configuration's
// checks accept is used: some fields are bound by others, contact_on_N > contact_off_N).
std::vector<std::string> candidates(const Leaf& l) {
  std::vector<std::string> c;
  switch (l.kind) {
    case Leaf::kNumber: {
      const double d = std::stod(l.value);
      const config::Range& r = l.range;
      std::vector<double> xs = {d * 1.1,   d * 0.9,   d + 0.01, d - 0.01,
                                d + 0.001, d - 0.001, d + 1.0,  d - 1.0};
      if (std::isfinite(r.lo) && std::isfinite(r.hi)) xs.push_back(0.5 * (r.lo + r.hi));
      for (const double x : xs) {
        if (r.contains(x) && x != d) c.push_back(yaml::format_number(x));
      }
      break;
    }
    case Leaf::kInteger: {
      const long long d = std::stoll(l.value);
      for (const long long x : {d + 1, d - 1, d + 10}) {
        if (l.int_range.contains(x)) c.push_back(std::to_string(x));
      }
      break;
    }
    case Leaf::kFlag:
      c.push_back(l.value == "true" ? "false" : "true");
      break;
    case Leaf::kChoice:
      for (const std::string& o : l.options) {
        if (o != l.value) c.push_back(o);
      }
      break;
    case Leaf::kNumbers: {
      for (const double step : {0.01, -0.01}) {
        std::string v = "[";
        for (std::size_t i = 0; i < l.numbers.size(); ++i) {
          v += (i > 0 ? ", " : "") +
               yaml::format_number(l.numbers[i] + step * (1.0 + 0.1 * static_cast<double>(i)));
        }
        c.push_back(v + "]");
      }
      break;
    }
    case Leaf::kText:
      c.push_back("\"/var/log/icub/state.csv\"");
      break;
  }
  return c;
}

// Fields that only change together: the controller's and its estimator's period.
std::string with_coupled(const std::string& path, const std::string& value) {
  if (path == "controller.period_s" || path == "controller.estimator.period_s") {
    return "controller:\n  period_s: " + value + "\n  estimator:\n    period_s: " + value + "\n";
  }
  return yaml_setting(path, value);
}

TEST(RobotConfig, DefaultsRoundTripFieldByField) {
  const RobotConfig defaults = default_robot_config();
  const std::string text = write_robot_config(defaults);
  const RobotConfig back = parse_robot_config(text, "defaults.yaml", RobotConfig{});
  expect_equal_field_by_field(back, defaults);
  // The written text names every leaf once.
  for (const Leaf& l : flatten(defaults)) {
    const std::string key = l.path.substr(l.path.rfind('.') + 1);
    EXPECT_NE(text.find(key + ": " + l.value), std::string::npos) << l.path;
  }
}

TEST(RobotConfig, ANonDefaultConfigurationRoundTripsFieldByField) {
  RobotConfig c = default_robot_config();
  c.controller.momentum.com_kp_1ps2 = 0.1 + 0.2;  // not a short decimal
  c.controller.contact.friction_coefficient = 1.0 / 7.0;
  c.controller.contact.regularisation_force = 1.2345678901234567e-7;
  c.controller.estimator.initial_xy_m = Eigen::Vector2d(0.1, -1.0 / 3.0);
  c.controller.estimator.initial_heading_foot = model::Foot::kRight;
  c.controller.step.model = control::PlacementModel::kLip;
  c.controller.step.enabled = false;
  c.controller.step.trigger.min_ticks = 5;
  c.controller.safety.max_failed_ticks = 7;
  c.startup.crane.home_rad[3] = 0.123456789012345;
  c.startup.crane.calibration.samples = 2000;
  c.startup.startup.attempts = 5;
  c.startup.startup.joint_mode = firmware_if::ControlMode::kPosition;
  c.runner.realtime.cpu = 3;
  c.runner.realtime.prefault_heap_bytes = 64u << 20;
  c.runner.overrun.policy = OverrunPolicy::kLenient;
  c.runner.overrun.hard_deadline_ns = 750'000;
  c.runner.csv_path =
      "/var/log/icub/a \"quoted\" state\twith\x01"
      "controls\n.csv";
  c.runner.candump_path = "";
  const RobotConfig back = parse_robot_config(write_robot_config(c), "custom.yaml");
  expect_equal_field_by_field(back, c);
  EXPECT_EQ(back.runner.csv_path, c.runner.csv_path);
  EXPECT_EQ(back.controller.momentum.com_kp_1ps2, 0.1 + 0.2);
  const std::vector<Leaf> changed = flatten(c), defaults = flatten(default_robot_config());
  int differing = 0;
  for (std::size_t i = 0; i < changed.size(); ++i)
    differing += changed[i].value != defaults[i].value;
  EXPECT_EQ(differing, 18);  // all but candump_path ("" by default too)
}

TEST(RobotConfig, TheShippedFileHoldsTheDefaults) {
  const RobotConfig shipped =
      load_robot_config(std::string(ICUB_SOURCE_DIR) + "/hil/runtime/robot.yaml", RobotConfig{});
  expect_equal_field_by_field(shipped, default_robot_config());
}

TEST(RobotConfig, EveryControllerFieldIsSettableFromTheFile) {
  const RobotConfig defaults = default_robot_config();
  const std::map<std::string, std::string> before = values(flatten(defaults));
  const std::vector<Leaf> leaves = flatten(defaults.controller, "controller");
  ASSERT_GT(leaves.size(), 80u);
  for (const Leaf& l : leaves) {
    bool set = false;
    for (const std::string& v : candidates(l)) {
      RobotConfig read;
      try {
        read = parse_robot_config(with_coupled(l.path, v), "one_field.yaml");
      } catch (const std::runtime_error&) {
        continue;  // bound by another field: the next candidate
      }
      const control::Controller controller(model::icub_model(), read.controller);
      std::map<std::string, std::string> running =
          values(flatten(controller.config(), "controller"));
      std::map<std::string, std::string> expected = before;
      expected[l.path] = v;
      if (l.path == "controller.period_s" || l.path == "controller.estimator.period_s") {
        expected["controller.period_s"] = v;
        expected["controller.estimator.period_s"] = v;
      }
      for (const auto& [path, value] : running) {
        EXPECT_EQ(value, expected.at(path)) << "setting " << l.path << " to " << v;
      }
      set = true;
      break;
    }
    EXPECT_TRUE(set) << l.path << ": no candidate value was accepted";
  }
}

TEST(RobotConfig, EveryStartupAndRunnerFieldIsSettableFromTheFile) {
  const RobotConfig defaults = default_robot_config();
  const std::map<std::string, std::string> before = values(flatten(defaults));
  std::vector<Leaf> leaves = flatten(defaults.startup, "startup");
  for (const Leaf& l : flatten(defaults.runner, "runner")) leaves.push_back(l);
  ASSERT_GT(leaves.size(), 40u);
  for (const Leaf& l : leaves) {
    bool set = false;
    for (const std::string& v : candidates(l)) {
      RobotConfig read;
      try {
        read = parse_robot_config(yaml_setting(l.path, v), "one_field.yaml");
      } catch (const std::runtime_error&) {
        continue;
      }
      std::map<std::string, std::string> expected = before;
      expected[l.path] = v;
      for (const auto& [path, value] : values(flatten(read))) {
        EXPECT_EQ(value, expected.at(path)) << "setting " << l.path << " to " << v;
      }
      set = true;
      break;
    }
    EXPECT_TRUE(set) << l.path << ": no candidate value was accepted";
  }
}

std::string error_of(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  try {
    load_robot_config(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(RobotConfig, BadFilesNameTheFileTheLineAndTheField) {
  const std::string dir = ::testing::TempDir();
  EXPECT_EQ(error_of("unknown.yaml", "controller:\n  momentum:\n    com_kp: 3\n"),
            dir +
                "/unknown.yaml:3: controller.momentum.com_kp: expected one of com_kp_1ps2, "
                "com_kd_1ps, com_kd_without_imu_1ps, com_ki_1ps3, angular_kd_1ps, "
                "base_orientation_kp_Nmprad, "
                "base_orientation_kp_two_feet_Nmprad, angular_ki_1ps2, got the unknown key "
                "'com_kp'");
  EXPECT_EQ(error_of("section.yaml", "controllers:\n  period_s: 0.001\n"),
            dir +
                "/section.yaml:1: controllers: expected one of controller, startup, runner, "
                "got the unknown key 'controllers'");
  EXPECT_EQ(
      error_of("duplicate.yaml", "runner:\n  csv_every: 5\n  duration_s: 1\n  csv_every: 6\n"),
      dir +
          "/duplicate.yaml:4:3: runner.csv_every: found 'csv_every' a second time (first at "
          "line 2), expected each key once");
  EXPECT_EQ(error_of("type.yaml", "controller:\n  momentum:\n    com_kp_1ps2: abc\n"),
            dir +
                "/type.yaml:3: controller.momentum.com_kp_1ps2: expected a finite number >= 0, "
                "got 'abc'");
  EXPECT_EQ(error_of("flag.yaml", "controller:\n  step:\n    enabled: 2\n"),
            dir + "/flag.yaml:3: controller.step.enabled: expected true or false, got '2'");
  EXPECT_EQ(error_of("map.yaml", "controller:\n  step: [1, 2]\n"),
            dir +
                "/map.yaml:2: controller.step: expected a map with keys enabled, model, trigger, "
                "limits, swing, min_swing_fraction, cop_margin_m, stance_toe_inset_m, "
                "stance_outer_widen_m, steer_icp_to_swing_side, capture_lead_s, "
                "trigger_angular_momentum_gain, max_late_s, kinematic_touchdown_height_m, "
                "load_duration_s, recentre_duration_s, touchdown_capture_s, posture_from_ik, "
                "com_from_ik_filter, com_filter_duration_s, two_feet, adaptive_step_time, "
                "min_step_time_s, step_time_margin_m, got [1, 2]");
  EXPECT_EQ(error_of("nan.yaml", "controller:\n  swing:\n    kp_1ps2: .nan\n"),
            dir +
                "/nan.yaml:3: controller.swing.kp_1ps2: expected a finite number >= 0, got "
                "'.nan'");
  EXPECT_EQ(error_of("inf.yaml", "startup:\n  crane:\n    home_rad: [0, .inf]\n"),
            dir + "/inf.yaml:3: startup.crane.home_rad: expected a list of " +
                std::to_string(model::kNumJoints) +
                " numbers, each a finite number, got [0, .inf]");
  EXPECT_EQ(error_of("range.yaml", "controller:\n  step:\n    swing:\n      step_time_s: 3\n"),
            dir +
                "/range.yaml:4: controller.step.swing.step_time_s: expected a finite number in "
                "[0.1, 2], got '3'");
  EXPECT_EQ(error_of("int.yaml", "runner:\n  realtime:\n    priority: 120\n"),
            dir +
                "/int.yaml:3: runner.realtime.priority: expected an integer in [0, 99], got "
                "'120'");
  EXPECT_EQ(error_of("choice.yaml", "runner:\n  overrun:\n    policy: loose\n"),
            dir + "/choice.yaml:3: runner.overrun.policy: expected lenient or strict, got 'loose'");
  // A rule relating two fields: the constructor's message with the file and the line.
  EXPECT_EQ(error_of("relation.yaml", "controller:\n  step:\n    touchdown_capture_s: 2\n"),
            dir +
                "/relation.yaml:3: controller.step.touchdown_capture_s: expected < "
                "controller.step.recentre_duration_s (s)");
  EXPECT_EQ(
      error_of("position.yaml",
               "startup:\n  crane:\n    enabled: false\n  interface:\n    joint_mode: position\n"),
      dir +
          "/position.yaml:5: startup.interface.joint_mode: expected torque without the crane "
          "start-up (position mode is the crane start-up's, startup.crane.enabled: true)");
  std::string home = "[3";  // the first joint far outside its limits
  for (int j = 1; j < model::kNumJoints; ++j) home += ", 0";
  const std::string home_error =
      error_of("home.yaml", "startup:\n  crane:\n    home_rad: " + home + "]\n");
  EXPECT_EQ(home_error.rfind(dir +
                                 "/home.yaml:3: startup.crane.home_rad: expected inside the joint "
                                 "limits: " +
                                 std::string(model::kJointNames[0]) + " 3.000000 rad outside [",
                             0),
            0u)
      << home_error;
  EXPECT_EQ(error_of("deadline.yaml", "runner:\n  overrun:\n    hard_deadline_ns: 1000000\n"),
            dir +
                "/deadline.yaml:3: runner.overrun.hard_deadline_ns: expected < controller.period_s "
                "(ns; 0: none)");
  EXPECT_EQ(error_of("empty.yaml", ""),
            dir +
                "/empty.yaml: (top level): found nothing (an empty or comment-only file), "
                "expected a map with the sections controller, startup, runner");
  EXPECT_EQ(error_of("comments.yaml", "# nothing but a comment\n\n"),
            dir +
                "/comments.yaml: (top level): found nothing (an empty or comment-only file), "
                "expected a map with the sections controller, startup, runner");
  EXPECT_EQ(error_of("two.yaml", "runner:\n  csv_every: 5\n---\nrunner:\n  csv_every: 6\n"),
            dir +
                "/two.yaml:3:1: (top level): found a second YAML document, expected one "
                "document per file");
  EXPECT_EQ(error_of("cut.yaml", "runner:\n  csv_every: 5"),
            dir +
                "/cut.yaml:2: expected the robot configuration file (YAML, "
                "hil/runtime/robot.yaml) to end with a newline, got a last line without one "
                "(cut short?)");
  EXPECT_EQ(error_of("list.yaml", "- controller\n"),
            dir +
                "/list.yaml: (top level): found a list, expected a map with the sections "
                "controller, startup, runner");
  std::filesystem::create_directories(dir + "/robot_config_dir.yaml");
  try {
    load_robot_config(dir + "/robot_config_dir.yaml");
    ADD_FAILURE() << "a directory was read";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()),
              dir +
                  "/robot_config_dir.yaml: expected the robot configuration file "
                  "(YAML, hil/runtime/robot.yaml), got a directory");
  }
  EXPECT_NE(
      error_of("syntax.yaml", "controller:\n  period_s: [0.001\n").find(dir + "/syntax.yaml:"),
      std::string::npos);
}

TEST(RobotConfig, AbsentKeysKeepTheBase) {
  RobotConfig base = default_robot_config();
  base.controller.momentum.com_kd_1ps = 12.5;
  const RobotConfig c =
      parse_robot_config("controller:\n  momentum:\n    com_kp_1ps2: 40\n", "partial.yaml", base);
  EXPECT_EQ(c.controller.momentum.com_kp_1ps2, 40.0);
  EXPECT_EQ(c.controller.momentum.com_kd_1ps, 12.5);
  EXPECT_EQ(c.runner.csv_every, 10);
  // An empty section sets nothing.
  expect_equal_field_by_field(parse_robot_config("controller:\nrunner:\n", "sections.yaml"),
                              default_robot_config());
}

}  // namespace
}  // namespace icub::hil
