#include "hil/experiments/push_experiment.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <ostream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "control/controller.hpp"
#include "firmware_if/config_yaml.hpp"
#include "firmware_if/yaml_reader.hpp"
#include "hil/experiments/csv_row.hpp"
#include "hil/experiments/push_runner.hpp"
#include "hil/experiments/run_files.hpp"
#include "sim/scenario_dump.hpp"

namespace icub::hil {
namespace {

using control::Phase;
using yaml::optional;
using yaml::Reader;

void read_push(const Reader& r, const YAML::Node& n, PushExperiment& e) {
  const std::string path = "experiment.push";
  r.check_map(n, path,
              {"after_one_foot_s", "j0_fraction", "impulse_Ns", "duration_s", "direction", "link",
               "point_m"});
  optional(n, "after_one_foot_s", [&](auto& x) {
    e.push_after_one_foot_s = r.non_negative(x, path + ".after_one_foot_s", 60.0, "s");
  });
  const bool j0 = n["j0_fraction"].IsDefined(), ns = n["impulse_Ns"].IsDefined();
  if (j0 && ns) {
    r.fail(n["impulse_Ns"], path, "both j0_fraction and impulse_Ns", "one of them");
  }
  optional(n, "j0_fraction", [&](auto& x) {
    e.push_j0_fraction = r.non_negative(x, path + ".j0_fraction", 100.0);
    e.push_impulse_Ns = 0.0;
  });
  optional(n, "impulse_Ns", [&](auto& x) {
    e.push_impulse_Ns = r.non_negative(x, path + ".impulse_Ns", 1e3, "N s");
    e.push_j0_fraction = 0.0;
  });
  optional(n, "duration_s",
           [&](auto& x) { e.push_duration_s = r.positive(x, path + ".duration_s", 10.0, "s"); });
  optional(n, "direction", [&](const YAML::Node& x) {
    const char* expected = "a non-zero list of 2 numbers (world x, y)";
    if (!x.IsSequence() || x.size() != 2)
      r.fail(x, path + ".direction", Reader::describe(x), expected);
    const double dx = r.number(x[0], path + ".direction[0]", -1e3, 1e3),
                 dy = r.number(x[1], path + ".direction[1]", -1e3, 1e3);
    const double len = std::hypot(dx, dy);
    if (!(len > 1e-9)) r.fail(x, path + ".direction", Reader::describe(x), expected);
    e.push_direction_xy = {dx / len, dy / len};
  });
  optional(n, "link", [&](const YAML::Node& x) { e.push_link = r.text(x, path + ".link"); });
  optional(n, "point_m", [&](auto& x) { e.push_point_m = r.vec3(x, path + ".point_m", 10.0); });
  // The scenario reader resolves link names and moves a frame's point to its body: reuse it on a
  // one-push scenario. Quoted: a name holding YAML ("root_link, link: l_foot") stays one string.
  const std::string probe = "pushes:\n  - {link: " + yaml::quoted(e.push_link) + ", point_m: [" +
                            yaml::format_number(e.push_point_m.x()) + ", " +
                            yaml::format_number(e.push_point_m.y()) + ", " +
                            yaml::format_number(e.push_point_m.z()) +
                            "], direction: [0, 1, 0], force_N: 0, start_s: 0, duration_s: 0.1}\n";
  try {
    const sim::Push p = sim::parse_scenario(probe, "").pushes.at(0).push;
    e.push_body = p.body;
    e.push_point_B_m = p.p_BPoint;
  } catch (const std::runtime_error& err) {
    const std::string m = err.what();
    const auto k = m.find("expected ");
    const YAML::Node x = n["link"];
    r.fail(x.IsDefined() ? x : n, path + ".link", "'" + e.push_link + "'",
           k == std::string::npos ? "a body or frame name" : m.substr(k + 9));
  }
  // The run's force, impulse over duration (1e308 N s over the default 0.1 s is not).
  if (!std::isfinite(e.push_impulse_Ns / e.push_duration_s)) {
    const YAML::Node x = ns ? n["impulse_Ns"] : n["duration_s"];
    r.fail(x, path + (ns ? ".impulse_Ns" : ".duration_s"), Reader::describe(x),
           "an impulse whose force over duration_s is finite");
  }
}

void read_experiment(const Reader& r, const YAML::Node& n, PushExperiment& e) {
  const std::string path = "experiment";
  r.check_map(
      n, path,
      {"one_foot_at_s", "stance", "rate_hz", "push", "stepping", "placement_model", "step_time_s",
       "trigger_angular_momentum_gain", "gain_ramp_s", "settle_s", "max_duration_s"});
  optional(n, "one_foot_at_s", [&](auto& x) {
    e.one_foot_at_s = r.non_negative(x, path + ".one_foot_at_s", 60.0, "s");
  });
  optional(n, "stance", [&](const YAML::Node& x) {
    const std::string s = r.text(x, path + ".stance");
    if (s == "left") {
      e.stance = model::Foot::kLeft;
    } else if (s == "right") {
      e.stance = model::Foot::kRight;
    } else {
      r.fail(x, path + ".stance", Reader::describe(x), "left or right");
    }
  });
  optional(n, "rate_hz", [&](const YAML::Node& x) {
    e.rate_hz = r.integer_in(x, path + ".rate_hz", 1, 1000000);
    if (e.rate_hz != 1000 && e.rate_hz != 100)
      r.fail(x, path + ".rate_hz", Reader::describe(x), "1000 or 100");
  });
  optional(n, "push", [&](auto& x) { read_push(r, x, e); });
  optional(n, "stepping", [&](auto& x) { e.stepping = r.boolean(x, path + ".stepping"); });
  optional(n, "placement_model", [&](const YAML::Node& x) {
    const std::string m = r.text(x, path + ".placement_model");
    if (m == "flip") {
      e.placement_model = control::PlacementModel::kFlip;
    } else if (m == "lip") {
      e.placement_model = control::PlacementModel::kLip;
    } else {
      r.fail(x, path + ".placement_model", Reader::describe(x), "flip or lip");
    }
  });
  optional(n, "step_time_s", [&](const YAML::Node& x) {
    e.step_time_s = r.number(x, path + ".step_time_s", 0.2, 2.0, "s");
  });
  optional(n, "trigger_angular_momentum_gain", [&](auto& x) {
    e.trigger_angular_momentum_gain =
        r.non_negative(x, path + ".trigger_angular_momentum_gain", 100.0);
  });
  optional(n, "gain_ramp_s", [&](const YAML::Node& x) {
    e.gain_ramp_s = r.non_negative(x, path + ".gain_ramp_s", 60.0, "s");
  });
  optional(n, "settle_s", [&](const YAML::Node& x) {
    e.settle_s = r.number(x, path + ".settle_s", kMinSettle_s, 600.0,
                          "s (recovered means standing at least 3 s after the last touchdown, "
                          "hil/experiments/recovery.hpp)");
  });
  optional(n, "max_duration_s", [&](auto& x) {
    e.max_duration_s = r.positive(x, path + ".max_duration_s", 3600.0, "s");
  });
}

}  // namespace

namespace {

// The controller: section (every control::ControllerConfig field, as in the robot configuration
// file). The experiment's own keys for five of them stay: each is mirrored from the section, and
// a file may give one or the other. The period is the experiment's rate_hz.
void read_controller(const std::string& source, const YAML::Node& root, PushExperiment& e) {
  const YAML::Node section = root["controller"];
  const YAML::Node experiment = root["experiment"];
  yaml::read_fields(source, section, "controller", e.controller);
  auto given = [](const YAML::Node& n, std::initializer_list<const char*> path) {
    const YAML::Node none(YAML::NodeType::Undefined);
    if (!n.IsDefined()) return none;  // a missing key's node is invalid: no reset() on it
    YAML::Node at;
    at.reset(n);
    for (const char* key : path) {
      if (!at.IsMap()) return none;
      const YAML::Node next = static_cast<const YAML::Node&>(at)[key];
      if (!next.IsDefined()) return none;
      at.reset(next);
    }
    return at;
  };
  auto mirror = [&](const char* legacy, std::initializer_list<const char*> path, auto& field,
                    const auto& value) {
    const YAML::Node in_section = given(section, path);
    if (!in_section.IsDefined()) return;
    if (given(experiment, {legacy}).IsDefined()) {
      std::string dotted = "controller";
      for (const char* key : path) dotted += std::string(".") + key;
      yaml::fail_field(source, in_section, dotted,
                       "either this or experiment." + std::string(legacy), "both");
    }
    field = value;
  };
  const control::ControllerConfig& c = e.controller;
  mirror("stepping", {"step", "enabled"}, e.stepping, c.step.enabled);
  mirror("placement_model", {"step", "model"}, e.placement_model, c.step.model);
  mirror("step_time_s", {"step", "swing", "step_time_s"}, e.step_time_s, c.step.swing.step_time_s);
  mirror("trigger_angular_momentum_gain", {"step", "trigger_angular_momentum_gain"},
         e.trigger_angular_momentum_gain, c.step.trigger_angular_momentum_gain);
  mirror("gain_ramp_s", {"gain_ramp_s"}, e.gain_ramp_s, c.gain_ramp_s);
  const control::ControllerConfig profile = experiment_controller_config(e);
  auto same_period = [&](std::initializer_list<const char*> path, const char* dotted, double value,
                         double expected) {
    const YAML::Node n = given(section, path);
    if (n.IsDefined() && value != expected) {
      yaml::fail_field(source, n, dotted,
                       yaml::format_number(expected) + " s (experiment.rate_hz " +
                           std::to_string(e.rate_hz) + ")",
                       yaml::Reader::describe(n));
    }
  };
  same_period({"period_s"}, "controller.period_s", c.period_s, profile.period_s);
  same_period({"estimator", "period_s"}, "controller.estimator.period_s", c.estimator.period_s,
              profile.estimator.period_s);
  // The rules relating fields, with the file and line.
  try {
    const control::Controller controller(model::icub_model(), experiment_controller_config(e));
  } catch (const std::invalid_argument& err) {
    const std::string what = err.what();
    const int line = yaml::line_of(root, what.substr(0, what.find(':')));
    throw std::runtime_error(source + (line > 0 ? ":" + std::to_string(line) : "") + ": " + what);
  }
}

// The plant steps once a controller period: sim.period_s is 1 / experiment.rate_hz (refused if the
// file says otherwise); sim.substeps as given, else the default physics sub-step's count.
void plant_period(const Reader& r, const YAML::Node& root, PushExperiment& e) {
  const double period_s = 1.0 / e.rate_hz;
  const YAML::Node sim = root["sim"];
  const bool section = sim.IsDefined() && sim.IsMap();
  if (section && sim["period_s"].IsDefined() && e.scenario.sim.period_s != period_s) {
    r.fail(sim["period_s"], "sim.period_s", Reader::describe(sim["period_s"]),
           yaml::format_number(period_s) + " (experiment.rate_hz " + std::to_string(e.rate_hz) +
               ": the plant steps once a controller period)");
  }
  if (!(section && sim["substeps"].IsDefined())) {
    const sim::SimConfig d;
    e.scenario.sim.substeps = static_cast<int>(std::lround(period_s * d.substeps / d.period_s));
  }
  e.scenario.sim.period_s = period_s;
}

}  // namespace

void set_rate(PushExperiment& e, int rate_hz) {
  const double period_s = 1.0 / rate_hz;
  const double substep_s = e.scenario.sim.period_s / e.scenario.sim.substeps;
  e.rate_hz = rate_hz;
  e.scenario.sim.period_s = period_s;
  e.scenario.sim.substeps = static_cast<int>(std::max(1L, std::lround(period_s / substep_s)));
}

namespace {

// The push is applied whole: at least one physics sub-step long, and over before max_duration_s
// even if one-foot balance were reached the moment it is requested (after the gain ramp).
void check_push_applies(const Reader& r, const YAML::Node& root, const PushExperiment& e) {
  const YAML::Node x = root["experiment"];
  const YAML::Node push = x.IsDefined() ? x["push"] : YAML::Node();
  const double dt = e.scenario.sim.period_s / e.scenario.sim.substeps;
  if (e.push_duration_s < dt) {
    r.fail(push.IsDefined() && push["duration_s"].IsDefined() ? push["duration_s"] : root,
           "experiment.push.duration_s", yaml::format_number(e.push_duration_s) + " s",
           "at least one physics sub-step, sim.period_s / sim.substeps = " +
               yaml::format_number(dt) + " s");
  }
  const double end_s =
      std::max(e.one_foot_at_s, e.gain_ramp_s) + e.push_after_one_foot_s + e.push_duration_s;
  if (end_s > e.max_duration_s) {
    const bool given = x.IsDefined() && x["max_duration_s"].IsDefined();
    r.fail(given ? x["max_duration_s"] : root, "experiment.max_duration_s",
           yaml::format_number(e.max_duration_s) + " s",
           "a run long enough for the push to end, > " + yaml::format_number(end_s) +
               " s (one_foot_at_s or gain_ramp_s, + push.after_one_foot_s + push.duration_s)");
  }
}

}  // namespace

PushExperiment parse_push_experiment(const std::string& yaml_text, const std::string& source) {
  PushExperiment e;
  const Reader r(source);
  const YAML::Node root = yaml::load_document(yaml_text, source);
  // The scenario sections an experiment does not use are refused, not ignored: it applies its own
  // push, lasts max_duration_s, starts standing and is balanced by the controller.
  const std::pair<const char*, const char*> unused[] = {
      {"pushes", "the experiment's one push, experiment.push"},
      {"duration_s", "the experiment's length, experiment.max_duration_s"},
      {"initial", "no initial section (the experiment starts standing, settled)"},
      {"posture_hold", "no posture_hold (the experiment's controller holds the robot)"}};
  for (const auto& [key, instead] : unused) {
    if (root[key].IsDefined()) {
      r.fail(root[key], key, "a scenario section an experiment does not use", instead);
    }
  }
  e.scenario = sim::parse_scenario(yaml_text, source, {"experiment", "controller"});
  e.source = source;
  if (!e.scenario.description.empty()) e.description = e.scenario.description;
  if (root["experiment"].IsDefined()) read_experiment(r, root["experiment"], e);
  if (root["controller"].IsDefined()) read_controller(source, root, e);
  plant_period(r, root, e);
  check_push_applies(r, root, e);
  return e;
}

PushExperiment load_push_experiment(const std::string& path) {
  return parse_push_experiment(
      yaml::read_text_file(path, "experiment file (YAML, hil/experiments/push_experiment.hpp)"),
      path);
}

std::string experiment_yaml(const PushExperiment& e) {
  using yaml::format_number;
  std::string out = "description: " + yaml::quoted(e.description) + "\nexperiment:\n";
  auto line = [&out](const char* indent, const char* key, const std::string& value) {
    out += std::string(indent) + key + ": " + value + "\n";
  };
  line("  ", "one_foot_at_s", format_number(e.one_foot_at_s));
  line("  ", "stance", e.stance == model::Foot::kLeft ? "left" : "right");
  line("  ", "rate_hz", std::to_string(e.rate_hz));
  out += "  push:\n";
  line("    ", "after_one_foot_s", format_number(e.push_after_one_foot_s));
  if (e.push_j0_fraction > 0.0) {
    line("    ", "j0_fraction", format_number(e.push_j0_fraction));
  } else {
    line("    ", "impulse_Ns", format_number(e.push_impulse_Ns));
  }
  line("    ", "duration_s", format_number(e.push_duration_s));
  line("    ", "direction",
       "[" + format_number(e.push_direction_xy[0]) + ", " + format_number(e.push_direction_xy[1]) +
           "]");
  line("    ", "link", yaml::quoted(e.push_link));
  line("    ", "point_m",
       "[" + format_number(e.push_point_m.x()) + ", " + format_number(e.push_point_m.y()) + ", " +
           format_number(e.push_point_m.z()) + "]");
  line("  ", "stepping", e.stepping ? "true" : "false");
  line("  ", "placement_model",
       e.placement_model == control::PlacementModel::kFlip ? "flip" : "lip");
  line("  ", "step_time_s", format_number(e.step_time_s));
  line("  ", "trigger_angular_momentum_gain", format_number(e.trigger_angular_momentum_gain));
  line("  ", "gain_ramp_s", format_number(e.gain_ramp_s));
  line("  ", "settle_s", format_number(e.settle_s));
  line("  ", "max_duration_s", format_number(e.max_duration_s));
  yaml::write_fields(out, "controller", experiment_controller_config(e));
  return out + sim::plant_sections_yaml(e.scenario);
}

control::ControllerConfig experiment_controller_config(const PushExperiment& e) {
  control::ControllerConfig c = e.controller;
  const control::ControllerConfig profile =
      e.rate_hz == 100 ? control::controller_config_100hz() : control::ControllerConfig{};
  c.period_s = profile.period_s;
  c.estimator.period_s = profile.estimator.period_s;
  c.step.enabled = e.stepping;
  c.step.model = e.placement_model;
  c.step.swing.step_time_s = e.step_time_s;
  c.step.trigger_angular_momentum_gain = e.trigger_angular_momentum_gain;
  c.gain_ramp_s = e.gain_ramp_s;
  return c;
}

namespace {

template <class Runner>
PushResult run_with(Runner& runner, const PushExperiment& e, std::ostream* csv,
                    std::ostream* progress) {
  if (csv != nullptr) runner.write_csv_header(*csv);
  // A failed set-up is run_push()'s to report (no push, the reason in the result).
  (void)runner.run_setup(csv, progress);
  return runner.run_push(runner.default_impulse_Ns(), e.push_direction_xy, csv, progress);
}

void can_statistics(CanLoop& loop, PushResult& r) {
  PushResult::Can& c = r.can;
  c.used = true;
  c.buses = loop.num_buses();
  c.crane_cycles = loop.crane_cycles();
  const double simulated_s = static_cast<double>(loop.cycles() * loop.period_ns()) * 1e-9;
  const firmware_if::RobotInterface& host = loop.node().interface();
  for (int b = 0; b < c.buses; ++b) {
    const firmware_if::VirtualBus& bus = loop.bus(b);
    c.frames += bus.frames_on_wire();
    const double load = static_cast<double>(bus.busy_ns()) * 1e-9 / simulated_s;
    if (load > c.busiest_load) {
      c.busiest_load = load;
      c.busiest_bus = host.topology().buses[static_cast<std::size_t>(b)].name;
    }
    const firmware_if::BusCounters& n = host.counters(b);
    c.setpoint_frames += n.setpoint_frames;
    c.rejected += n.decode.rejected();
    c.unknown_source += n.unknown_source;
    c.send_failures += n.send_failures;
  }
  c.candump_lost = loop.candump_overwritten();
  c.crane_startup = loop.node().config().crane.enabled;
  if (c.crane_startup) {
    c.startup_phase_end_s = loop.startup_phase_end_s();
    const auto& offsets = loop.node().interface().ft_offsets();
    for (std::size_t f = 0; f < 2; ++f) {
      for (std::size_t k = 0; k < 3; ++k) {
        c.ft_offsets[f][k] = offsets[f].force_N[k];
        c.ft_offsets[f][k + 3] = offsets[f].torque_Nm[k];
      }
    }
  }
}

}  // namespace

PushResult run_push_experiment(const PushExperiment& e, std::ostream* csv, std::ostream* progress,
                               const PushRunOptions& run) {
  const auto wall_start = std::chrono::steady_clock::now();
  PushResult r;
  if (run.transport == PushTransport::kCan) {
    PushLoopOptions o;
    o.crane_startup = run.crane_startup;
    // Room for the whole run: about 40 frames a period on the nine buses (plus the crane
    // start-up's seconds).
    if (run.candump != nullptr) {
      const double startup_s = run.crane_startup ? 20.0 : 0.0;
      o.candump_capacity =
          static_cast<std::size_t>(64.0 * (e.max_duration_s + startup_s) * e.rate_hz);
    }
    const auto runner = std::make_unique<CanPushRunner>(e, o);
    r = run_with(*runner, e, csv, progress);
    can_statistics(runner->loop(), r);
    if (run.candump != nullptr) runner->loop().flush_candump(*run.candump);
  } else {
    const auto runner = std::make_unique<PushRunner>(e);
    r = run_with(*runner, e, csv, progress);
  }
  const std::chrono::duration<double> wall = std::chrono::steady_clock::now() - wall_start;
  r.wall_s = wall.count();
  return r;
}

namespace {

// The summary's end: standing and the judgement, the fall, the faults, recovered and why not.
std::string judgement_lines(const PushExperiment& e, const PushResult& r) {
  std::string out;
  char buf[768];
  auto add = [&](const char* fmt, auto... args) {
    if constexpr (sizeof...(args) == 0) {
      out += fmt;
    } else {
      std::snprintf(buf, sizeof buf, fmt, args...);
      out += buf;
    }
  };
  const sim::StandingConfig standing = standing_config(e);
  if (r.judged) {
    add("  at %.3f s (%.1f s after the %s): %s; CoM %.1f mm %s the support, base tilt %.1f deg\n",
        r.judged_at_s, r.judged_at_s - (r.touched_down ? r.last_touchdown_s : r.push_end_s),
        r.touched_down ? "last touchdown" : "push's end",
        sim::describe_standing(r.standing, standing).c_str(), 1e3 * std::abs(r.com_margin_m),
        r.com_margin_m >= 0.0 ? "inside" : "outside", r.base_tilt_deg);
  } else if (r.standing_end.time_s >= 0.0) {
    add("  not judged; at the run's end (%.3f s): %s\n", r.standing_end.time_s,
        sim::describe_standing(r.standing_end, standing).c_str());
  }
  if (r.diverged_s >= 0.0) {
    add("  DIVERGED at t = %.6f s (%s): the simulation stopped, the run is not judged\n",
        r.diverged_s, sim::to_string(r.divergence));
  }
  if (r.fall.fallen) {
    add("  fall: YES, %s at %.3f s%s%s\n", sim::to_string(r.fall.reason), r.fall_time_s,
        r.fall.body >= 0 ? ", body " : "",
        r.fall.body >= 0 ? model::generated::kBodies[r.fall.body].name : "");
  } else {
    add("  fall: no (only the soles touched the ground)\n");
  }
  add("  faults: %s; final phase: %s\n", fault_names(r.faults).c_str(),
      control::phase_name(r.final_phase));
  if (r.recovered) {
    add("  recovered: yes (standing %.1f s after the %s)\n", e.settle_s,
        r.touched_down ? "last touchdown" : "push's end");
  } else {
    add("  recovered: NO (%s)\n", recovery_failure_names(r.recovery_failures).c_str());
  }
  return out;
}

}  // namespace

std::string format_push_result(const PushExperiment& e, const PushResult& r) {
  std::string out;
  char buf[512];
  auto add = [&](const char* fmt, auto... args) {
    if constexpr (sizeof...(args) == 0) {
      out += fmt;  // a plain line: no format string to interpret
    } else {
      std::snprintf(buf, sizeof buf, fmt, args...);
      out += buf;
    }
  };
  add("push recovery: %s%s%s\n", e.description.c_str(), e.source.empty() ? "" : " (",
      e.source.empty() ? "" : (e.source + ")").c_str());
  add("  %.3f s simulated in %.2f s; controller %d Hz, stepping %s, placement %s, T %.2f s\n",
      r.simulated_s, r.wall_s, e.rate_hz, e.stepping ? "on" : "off",
      e.placement_model == control::PlacementModel::kFlip ? "FLIP (eq. 8)" : "LIP (eq. 7)",
      e.step_time_s);
  if (r.can.used) {
    add("  over CAN (%s): %d buses, %llu frames, busiest %s at %.1f%%", r.can.how, r.can.buses,
        static_cast<unsigned long long>(r.can.frames), r.can.busiest_bus.c_str(),
        100.0 * r.can.busiest_load);
    if (!r.can.crane_startup) {
      add("; start-up %lld periods on the crane", static_cast<long long>(r.can.crane_cycles));
    }
    if (r.can.host_counters) {
      add("; %llu setpoint frames, %llu rejected, %llu from unknown sources, %llu send failures",
          static_cast<unsigned long long>(r.can.setpoint_frames),
          static_cast<unsigned long long>(r.can.rejected),
          static_cast<unsigned long long>(r.can.unknown_source),
          static_cast<unsigned long long>(r.can.send_failures));
    }
    out += '\n';
    if (r.can.crane_startup) {
      const auto& t = r.can.startup_phase_end_s;
      add("  crane start-up: boards in position mode at %.3f s, homed at %.3f s, F/T calibrated "
          "at %.3f s, on the ground at %.3f s, torque mode at %.3f s\n",
          t[0], t[1], t[2], t[3], t[4]);
      for (std::size_t f = 0; f < 2; ++f) {
        const auto& o = r.can.ft_offsets[f];
        add("    %s F/T offset: force (%.2f, %.2f, %.2f) N, torque (%.3f, %.3f, %.3f) N m\n",
            f == 0 ? "left " : "right", o[0], o[1], o[2], o[3], o[4], o[5]);
      }
    }
  } else {
    add("  in process (no CAN): the controller reads the simulator's sensor models directly\n");
  }
  if (r.one_foot_reached_s < 0.0) {
    add("  one-foot balance never reached: no push\n");
  } else {
    add("  one-foot balance at %.3f s; push %.3f N s (%.2f J0; J0 %.3f, J1 %.3f N s) toward "
        "(%+.2f, %+.2f) at %.3f s for %.2f s\n",
        r.one_foot_reached_s, r.impulse_Ns, r.impulse_Ns / r.j0_Ns, r.j0_Ns, r.j1_Ns,
        e.push_direction_xy[0], e.push_direction_xy[1], r.push_start_s, e.push_duration_s);
  }
  if (r.triggered) {
    add("  trigger: %.3f s (%.3f s after the push started)\n", r.trigger_s,
        r.trigger_s - r.push_start_s);
  } else {
    add("  trigger: never\n");
  }
  if (r.touched_down) {
    add("  touchdown: %.3f s (%.3f s after the trigger)\n", r.touchdown_s,
        r.touchdown_s - r.trigger_s);
    add("  step: length %.3f m from the stance sole, travel %.3f m; landed %.1f mm from the "
        "final target%s\n",
        r.step_length_m, r.step_travel_m, 1e3 * r.landing_error_m,
        r.target_clamped ? " (target clamped to the reachable set)" : "");
    add("  capture point at touchdown: predicted (%+.3f, %+.3f) m at the trigger, (%+.3f, %+.3f) "
        "m at the end of the swing; actual ICP (%+.3f, %+.3f) m, %.1f mm %s the feet's hull\n",
        r.predicted_cp_at_trigger_W.x(), r.predicted_cp_at_trigger_W.y(), r.predicted_cp_last_W.x(),
        r.predicted_cp_last_W.y(), r.icp_at_touchdown_W.x(), r.icp_at_touchdown_W.y(),
        1e3 * std::abs(r.icp_margin_at_touchdown_m),
        r.icp_margin_at_touchdown_m >= 0.0 ? "inside" : "outside");
  } else if (r.triggered) {
    add("  touchdown: never\n");
  }
  out += judgement_lines(e, r);
  return out;
}

}  // namespace icub::hil
