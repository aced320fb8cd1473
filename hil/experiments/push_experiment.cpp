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

// The timing of a pushes: entry: exactly one of at_s, after_one_foot_s, after_trigger_s (with
// trigger: n), after_touchdown_s (with touchdown: n).
void read_timing(const Reader& r, const YAML::Node& n, const std::string& path, ExperimentPush& p) {
  struct Timing {
    const char* key;
    PushTiming timing;
    const char* count;  // the event's number key, or nullptr
  };
  static constexpr Timing kTimings[] = {
      {"at_s", PushTiming::kAt, nullptr},
      {"after_one_foot_s", PushTiming::kAfterOneFoot, nullptr},
      {"after_trigger_s", PushTiming::kAfterTrigger, "trigger"},
      {"after_touchdown_s", PushTiming::kAfterTouchdown, "touchdown"}};
  const Timing* given = nullptr;
  for (const Timing& t : kTimings) {
    const YAML::Node x = n[t.key];
    if (!x.IsDefined()) continue;
    if (given != nullptr) {
      r.fail(x, path + "." + t.key, std::string("both ") + given->key + " and " + t.key,
             "one timing: at_s, after_one_foot_s, after_trigger_s or after_touchdown_s");
    }
    given = &t;
    p.timing = t.timing;
    p.delay_s = r.non_negative(x, path + "." + t.key, 3600.0, "s");
  }
  if (given == nullptr) {
    r.fail(n, path, "a push without a timing",
           "one of at_s, after_one_foot_s, after_trigger_s or after_touchdown_s");
  }
  for (const Timing& t : kTimings) {
    if (t.count == nullptr || !n[t.count].IsDefined()) continue;
    const YAML::Node x = n[t.count];
    if (given != &t) {
      r.fail(x, path + "." + t.count, std::string(t.count) + " with " + given->key,
             std::string(t.count) + " only with " + t.key);
    }
    p.event = r.integer_in(x, path + "." + t.count, 1, 100);
  }
}

// push: (single) or one entry of pushes: (list_entry), at `path`.
void read_push(const Reader& r, const YAML::Node& n, const std::string& path, bool list_entry,
               ExperimentPush& p) {
  if (list_entry) {
    r.check_map(n, path,
                {"at_s", "after_one_foot_s", "after_trigger_s", "trigger", "after_touchdown_s",
                 "touchdown", "j0_fraction", "bound_fraction", "impulse_Ns", "duration_s",
                 "direction", "link", "point_m"});
    read_timing(r, n, path, p);
  } else {
    r.check_map(n, path,
                {"after_one_foot_s", "at_s", "j0_fraction", "bound_fraction", "impulse_Ns",
                 "duration_s", "direction", "link", "point_m"});
    if (n["after_one_foot_s"].IsDefined() && n["at_s"].IsDefined()) {
      r.fail(n["at_s"], path + ".at_s", "both after_one_foot_s and at_s", "one timing");
    }
    optional(n, "after_one_foot_s", [&](auto& x) {
      p.delay_s = r.non_negative(x, path + ".after_one_foot_s", 60.0, "s");
    });
    optional(n, "at_s", [&](auto& x) {
      p.timing = PushTiming::kAt;
      p.delay_s = r.non_negative(x, path + ".at_s", 3600.0, "s");
    });
  }
  const int given = (n["j0_fraction"].IsDefined() ? 1 : 0) +
                    (n["bound_fraction"].IsDefined() ? 1 : 0) +
                    (n["impulse_Ns"].IsDefined() ? 1 : 0);
  if (given > 1) {
    r.fail(n, path, "more than one of j0_fraction, bound_fraction and impulse_Ns", "one of them");
  }
  optional(n, "j0_fraction", [&](auto& x) {
    p.j0_fraction = r.non_negative(x, path + ".j0_fraction", 100.0);
    p.impulse_Ns = 0.0;
  });
  optional(n, "bound_fraction", [&](auto& x) {
    p.bound_fraction = r.positive(x, path + ".bound_fraction", 10.0);
    p.j0_fraction = 0.0;
    p.impulse_Ns = 0.0;
  });
  optional(n, "impulse_Ns", [&](auto& x) {
    p.impulse_Ns = r.non_negative(x, path + ".impulse_Ns", 1e3, "N s");
    p.j0_fraction = 0.0;
  });
  optional(n, "duration_s",
           [&](auto& x) { p.duration_s = r.positive(x, path + ".duration_s", 10.0, "s"); });
  optional(n, "direction", [&](const YAML::Node& x) {
    const char* expected = "a non-zero list of 2 numbers (world x, y)";
    if (!x.IsSequence() || x.size() != 2)
      r.fail(x, path + ".direction", Reader::describe(x), expected);
    const double dx = r.number(x[0], path + ".direction[0]", -1e3, 1e3),
                 dy = r.number(x[1], path + ".direction[1]", -1e3, 1e3);
    const double len = std::hypot(dx, dy);
    if (!(len > 1e-9)) r.fail(x, path + ".direction", Reader::describe(x), expected);
    p.direction_xy = {dx / len, dy / len};
  });
  optional(n, "link", [&](const YAML::Node& x) { p.link = r.text(x, path + ".link"); });
  optional(n, "point_m", [&](auto& x) { p.point_m = r.vec3(x, path + ".point_m", 10.0); });
  // The scenario reader resolves link names and moves a frame's point to its body: reuse it on a
  // one-push scenario. Quoted: a name holding YAML ("root_link, link: l_foot") stays one string.
  const std::string probe = "pushes:\n  - {link: " + yaml::quoted(p.link) + ", point_m: [" +
                            yaml::format_number(p.point_m.x()) + ", " +
                            yaml::format_number(p.point_m.y()) + ", " +
                            yaml::format_number(p.point_m.z()) +
                            "], direction: [0, 1, 0], force_N: 0, start_s: 0, duration_s: 0.1}\n";
  try {
    const sim::Push q = sim::parse_scenario(probe, "").pushes.at(0).push;
    p.body = q.body;
    p.point_B_m = q.p_BPoint;
  } catch (const std::runtime_error& err) {
    const std::string m = err.what();
    const auto k = m.find("expected ");
    const YAML::Node x = n["link"];
    r.fail(x.IsDefined() ? x : n, path + ".link", "'" + p.link + "'",
           k == std::string::npos ? "a body or frame name" : m.substr(k + 9));
  }
  // The run's force, impulse over duration (1e308 N s over the default 0.1 s is not).
  if (!std::isfinite(p.impulse_Ns / p.duration_s)) {
    const bool ns = n["impulse_Ns"].IsDefined();
    const YAML::Node x = ns ? n["impulse_Ns"] : n["duration_s"];
    r.fail(x, path + (ns ? ".impulse_Ns" : ".duration_s"), Reader::describe(x),
           "an impulse whose force over duration_s is finite");
  }
}

void read_pushes(const Reader& r, const YAML::Node& n, PushExperiment& e) {
  const std::string path = "experiment.pushes";
  const std::string expected =
      "a list of 1 to " + std::to_string(kMaxExperimentPushes) + " push maps";
  if (!n.IsSequence() || n.size() == 0 || n.size() > kMaxExperimentPushes) {
    r.fail(
        n, path,
        n.IsSequence() ? "a list of " + std::to_string(n.size()) + " items" : Reader::describe(n),
        expected);
  }
  e.pushes.assign(n.size(), ExperimentPush{});
  for (std::size_t i = 0; i < n.size(); ++i) {
    read_push(r, n[i], path + "[" + std::to_string(i) + "]", true, e.pushes[i]);
  }
  e.push_list = true;
}

void read_experiment(const Reader& r, const YAML::Node& n, PushExperiment& e) {
  const std::string path = "experiment";
  r.check_map(n, path,
              {"one_foot_at_s", "stance", "rate_hz", "push", "pushes", "stepping",
               "placement_model", "step_time_s", "trigger_angular_momentum_gain", "gain_ramp_s",
               "settle_s", "max_duration_s"});
  optional(n, "one_foot_at_s", [&](auto& x) {
    e.one_foot_at_s = r.non_negative(x, path + ".one_foot_at_s", 60.0, "s");
  });
  optional(n, "stance", [&](const YAML::Node& x) {
    const std::string s = r.text(x, path + ".stance");
    if (s == "left") {
      e.stance = model::Foot::kLeft;
    } else if (s == "right") {
      e.stance = model::Foot::kRight;
    } else if (s == "two_feet") {
      e.two_feet = true;
    } else {
      r.fail(x, path + ".stance", Reader::describe(x), "left, right or two_feet");
    }
  });
  optional(n, "rate_hz", [&](const YAML::Node& x) {
    e.rate_hz = r.integer_in(x, path + ".rate_hz", 1, 1000000);
    if (e.rate_hz != 1000 && e.rate_hz != 100)
      r.fail(x, path + ".rate_hz", Reader::describe(x), "1000 or 100");
  });
  if (n["push"].IsDefined() && n["pushes"].IsDefined()) {
    r.fail(n["pushes"], path + ".pushes", "both push and pushes", "one of them");
  }
  optional(n, "push", [&](auto& x) { read_push(r, x, path + ".push", false, e.pushes.at(0)); });
  optional(n, "pushes", [&](auto& x) { read_pushes(r, x, e); });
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

// Two feet: no one-foot balance, so no push after it and no one_foot_at_s; on one foot a single
// push: is timed after one-foot balance (a pushes: list may time one at_s).
void check_stance(const Reader& r, const YAML::Node& n, const PushExperiment& e) {
  const std::string path = "experiment";
  if (!e.two_feet) {
    const YAML::Node push = n["push"];
    if (push.IsDefined() && push.IsMap() && push["at_s"].IsDefined()) {
      r.fail(push["at_s"], path + ".push.at_s", "at_s on one foot",
             "after_one_foot_s (at_s with stance two_feet; a pushes: list times a push at_s on "
             "one foot)");
    }
    return;
  }
  if (n["one_foot_at_s"].IsDefined()) {
    r.fail(n["one_foot_at_s"], path + ".one_foot_at_s", "one_foot_at_s with stance two_feet",
           "no one_foot_at_s (two feet: no one-foot balance)");
  }
  for (std::size_t i = 0; i < e.pushes.size(); ++i) {
    if (e.pushes[i].timing != PushTiming::kAfterOneFoot) continue;
    const std::string at =
        e.push_list ? path + ".pushes[" + std::to_string(i) + "]" : path + ".push";
    const YAML::Node p = e.push_list ? YAML::Node(n["pushes"][i]) : YAML::Node(n["push"]);
    const bool given = p.IsDefined() && p.IsMap() && p["after_one_foot_s"].IsDefined();
    r.fail(given ? p["after_one_foot_s"] : (p.IsDefined() ? p : n["stance"]),
           given ? at + ".after_one_foot_s" : at,
           given ? std::string("a push after one-foot balance with stance two_feet")
                 : std::string("the default push (after one-foot balance) with stance two_feet"),
           e.push_list ? "at_s, after_trigger_s or after_touchdown_s (two feet: no one-foot "
                         "balance)"
                       : "a push timed at_s (two feet: no one-foot balance)");
  }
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

// Each push is applied whole: at least one physics sub-step long, and over before max_duration_s
// at its earliest: one-foot balance reached the moment it is requested (after the gain ramp), an
// event at the run's start.
void check_push_applies(const Reader& r, const YAML::Node& root, const PushExperiment& e) {
  const YAML::Node x = root["experiment"];
  const double dt = e.scenario.sim.period_s / e.scenario.sim.substeps;
  for (std::size_t i = 0; i < e.pushes.size(); ++i) {
    const ExperimentPush& p = e.pushes[i];
    const std::string path =
        e.push_list ? "experiment.pushes[" + std::to_string(i) + "]" : "experiment.push";
    // Copied, not assigned: assigning a missing key's node throws.
    const YAML::Node node = !x.IsDefined() ? YAML::Node()
                            : e.push_list  ? YAML::Node(x["pushes"][i])
                                           : YAML::Node(x["push"]);
    if (p.duration_s < dt) {
      r.fail(node.IsDefined() && node["duration_s"].IsDefined() ? node["duration_s"] : root,
             path + ".duration_s", yaml::format_number(p.duration_s) + " s",
             "at least one physics sub-step, sim.period_s / sim.substeps = " +
                 yaml::format_number(dt) + " s");
    }
    const bool one_foot = p.timing == PushTiming::kAfterOneFoot;
    const double from_s = one_foot ? std::max(e.one_foot_at_s, e.gain_ramp_s) : 0.0;
    const double end_s = from_s + p.delay_s + p.duration_s;
    if (end_s > e.max_duration_s) {
      const bool given = x.IsDefined() && x["max_duration_s"].IsDefined();
      const char* timing = p.timing == PushTiming::kAt               ? "at_s"
                           : p.timing == PushTiming::kAfterTrigger   ? "after_trigger_s"
                           : p.timing == PushTiming::kAfterTouchdown ? "after_touchdown_s"
                                                                     : "after_one_foot_s";
      const std::string short_path = e.push_list ? path.substr(11) : std::string("push");
      r.fail(given ? x["max_duration_s"] : root, "experiment.max_duration_s",
             yaml::format_number(e.max_duration_s) + " s",
             "a run long enough for " +
                 (e.push_list ? "push " + std::to_string(i + 1) : std::string("the push")) +
                 " to end, > " + yaml::format_number(end_s) + " s (" +
                 (one_foot ? "one_foot_at_s or gain_ramp_s, + " : "") + short_path + "." + timing +
                 " + " + short_path + ".duration_s)");
    }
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
      {"pushes", "the experiment's pushes, experiment.push or experiment.pushes"},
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
  if (root["experiment"].IsDefined()) {
    read_experiment(r, root["experiment"], e);
    check_stance(r, root["experiment"], e);
  }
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
  if (!e.two_feet) line("  ", "one_foot_at_s", format_number(e.one_foot_at_s));
  line("  ", "stance", e.two_feet ? "two_feet" : e.stance == model::Foot::kLeft ? "left" : "right");
  line("  ", "rate_hz", std::to_string(e.rate_hz));
  // A push's keys, one per line below `indent`; a list entry's first line after "- ".
  auto push = [&](const ExperimentPush& p, const char* first, const char* indent) {
    const char* key = "after_one_foot_s";
    std::string event;
    switch (p.timing) {
      case PushTiming::kAfterOneFoot:
        break;
      case PushTiming::kAt:
        key = "at_s";
        break;
      case PushTiming::kAfterTrigger:
        key = "after_trigger_s";
        event = "trigger";
        break;
      case PushTiming::kAfterTouchdown:
        key = "after_touchdown_s";
        event = "touchdown";
        break;
    }
    line(first, key, format_number(p.delay_s));
    if (!event.empty()) line(indent, event.c_str(), std::to_string(p.event));
    if (p.bound_fraction > 0.0) {
      line(indent, "bound_fraction", format_number(p.bound_fraction));
    } else if (p.j0_fraction > 0.0) {
      line(indent, "j0_fraction", format_number(p.j0_fraction));
    } else {
      line(indent, "impulse_Ns", format_number(p.impulse_Ns));
    }
    line(indent, "duration_s", format_number(p.duration_s));
    line(indent, "direction",
         "[" + format_number(p.direction_xy[0]) + ", " + format_number(p.direction_xy[1]) + "]");
    line(indent, "link", yaml::quoted(p.link));
    line(indent, "point_m",
         "[" + format_number(p.point_m.x()) + ", " + format_number(p.point_m.y()) + ", " +
             format_number(p.point_m.z()) + "]");
  };
  if (e.push_list) {
    out += "  pushes:\n";
    for (const ExperimentPush& p : e.pushes) push(p, "    - ", "      ");
  } else {
    out += "  push:\n";
    push(e.pushes.at(0), "    ", "    ");
  }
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
  return runner.run_push(runner.default_impulse_Ns(), e.pushes.at(0).direction_xy, csv, progress);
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

std::string event_name(PushTiming timing, int event) {
  switch (timing) {
    case PushTiming::kAfterOneFoot:
      return "one-foot balance";
    case PushTiming::kAt:
      return "t = 0";
    case PushTiming::kAfterTrigger:
      return "trigger " + std::to_string(event);
    case PushTiming::kAfterTouchdown:
      return "touchdown " + std::to_string(event);
  }
  return "";
}

// "1.35 s after one-foot balance", "at 2 s", "1 s after touchdown 1".
std::string when(PushTiming timing, double delay_s, int event) {
  char buf[64];
  if (timing == PushTiming::kAt) {
    std::snprintf(buf, sizeof buf, "at %.3f s", delay_s);
    return buf;
  }
  std::snprintf(buf, sizeof buf, "%.3f s after ", delay_s);
  return buf + event_name(timing, event);
}

}  // namespace

std::string push_event_name(const ExperimentPush& p) { return event_name(p.timing, p.event); }

int push_missed(const PushExperiment& e, const PushResult& r, std::string* why) {
  if (!e.push_list || r.fall.fallen || r.safe_stop_s >= 0.0 || r.diverged_s >= 0.0) return -1;
  for (int i = 0; i < r.num_pushes; ++i) {
    const AppliedPush& p = r.pushes[static_cast<std::size_t>(i)];
    if (p.applied || (p.start_s >= 0.0 && !p.too_late)) continue;  // applied, or no impulse
    if (why != nullptr) {
      char buf[256];
      const std::string event = event_name(p.timing, p.event);
      if (p.too_late) {
        std::snprintf(buf, sizeof buf,
                      "push %d never applied: it was due at %.3f s (%s), too late to end by the "
                      "run's end (experiment.max_duration_s)",
                      i + 1, p.start_s, when(p.timing, p.delay_s, p.event).c_str());
      } else if (p.timing == PushTiming::kAt) {
        std::snprintf(buf, sizeof buf, "push %d never applied: the run ended at %.3f s, before it",
                      i + 1, r.simulated_s);
      } else if (p.event_s >= 0.0) {
        std::snprintf(buf, sizeof buf,
                      "push %d never applied: its event (%s) came at %.3f s, the run ended at "
                      "%.3f s, before its start",
                      i + 1, event.c_str(), p.event_s, r.simulated_s);
      } else {
        std::snprintf(buf, sizeof buf, "push %d never applied: its event (%s) did not happen",
                      i + 1, event.c_str());
      }
      *why = buf;
    }
    return i;
  }
  return -1;
}

namespace {

// A pushes list: one-foot balance, then a line per push (push 1 with the bounds J0 and J1 toward
// it; the later ones with the ICP's margin in the support at their start).
std::string push_lines(const PushExperiment& e, const PushResult& r) {
  std::string out;
  char buf[512];
  if (e.two_feet) {
    out += "  on two feet (no one-foot balance)\n";
  } else if (r.one_foot_reached_s < 0.0) {
    out += "  one-foot balance never reached\n";
  } else {
    std::snprintf(buf, sizeof buf, "  one-foot balance at %.3f s\n", r.one_foot_reached_s);
    out += buf;
  }
  for (int i = 0; i < r.num_pushes; ++i) {
    const AppliedPush& p = r.pushes[static_cast<std::size_t>(i)];
    const std::string timing = when(p.timing, p.delay_s, p.event);
    if (!p.applied) {
      const char* why = p.too_late         ? "too late to end by the run's end"
                        : p.start_s >= 0.0 ? "no impulse"
                        : p.event_s >= 0.0 ? "the run ended before its start"
                                           : "its event did not happen";
      std::snprintf(buf, sizeof buf, "  push %d (%s): not applied, %s\n", i + 1, timing.c_str(),
                    why);
      out += buf;
      continue;
    }
    int n = std::snprintf(buf, sizeof buf, "  push %d: %.3f N s", i + 1, p.impulse_Ns);
    if (i == 0) {
      n += std::snprintf(buf + n, sizeof buf - static_cast<std::size_t>(n),
                         " (%.2f J0; J0 %.3f, J1 %.3f N s)", p.impulse_Ns / r.j0_Ns, r.j0_Ns,
                         r.j1_Ns);
    }
    n += std::snprintf(buf + n, sizeof buf - static_cast<std::size_t>(n),
                       " toward (%+.2f, %+.2f) at %.3f s for %.2f s (%s)", p.direction_xy[0],
                       p.direction_xy[1], p.start_s, p.end_s - p.start_s, timing.c_str());
    if (i > 0 && p.feet == 0) {
      std::snprintf(buf + n, sizeof buf - static_cast<std::size_t>(n), "; no foot on the ground");
    } else if (i > 0) {
      std::snprintf(buf + n, sizeof buf - static_cast<std::size_t>(n),
                    "; ICP %.1f mm %s %s; that support's J0 %.2f, J1 %.2f N s (the strategy's "
                    "bound %.2f, this push %.2f of it)",
                    1e3 * std::abs(p.icp_margin_m), p.icp_margin_m >= 0.0 ? "inside" : "outside",
                    p.feet == 3   ? "both feet"
                    : p.feet == 1 ? "the left foot"
                                  : "the right foot",
                    p.support_j0_Ns, p.support_j1_Ns, p.strategy_bound_Ns,
                    p.strategy_bound_Ns > 0.0 ? p.impulse_Ns / p.strategy_bound_Ns : 0.0);
    }
    out += buf;
    out += '\n';
  }
  return out;
}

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
  // Judged from the later of the last touchdown and the last push's end.
  const bool after_push = !r.touched_down || r.pushes_end_s > r.last_touchdown_s;
  const char* from = !after_push   ? "last touchdown"
                     : e.push_list ? "last push's end"
                                   : "push's end";
  if (r.judged) {
    add("  at %.3f s (%.1f s after the %s): %s; CoM %.1f mm %s the support, base tilt %.1f deg\n",
        r.judged_at_s, r.judged_at_s - (after_push ? r.pushes_end_s : r.last_touchdown_s), from,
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
    add("  recovered: yes (standing %.1f s after the %s)\n", e.settle_s, from);
  } else {
    add("  recovered: NO (%s)\n", recovery_failure_names(r.recovery_failures).c_str());
  }
  return out;
}

std::string step_plan_text(const StepRecord& s) {
  char buf[192];
  if (s.steps_to_capture > 0) {
    std::snprintf(buf, sizeof buf,
                  "captured by step %d of the plan (ICP %.1f mm beyond the support)",
                  s.steps_to_capture, 1e3 * s.icp_excess_m);
  } else {
    std::snprintf(buf, sizeof buf,
                  "not capturable: ICP %.1f mm beyond the support, bound %.1f mm within %d steps "
                  "(a best-effort step)",
                  1e3 * s.icp_excess_m, 1e3 * s.capturable_m, control::kMaxPlanSteps);
  }
  return buf;
}

// Each step: its trigger, stance, target, touchdown and the plan's verdict.
std::string step_lines(const PushResult& r) {
  std::string out;
  if (r.num_steps == 0) return out;
  char buf[512];
  std::snprintf(buf, sizeof buf, "  steps: %d\n", r.num_steps);
  out += buf;
  for (int i = 0; i < std::min(r.num_steps, kMaxRecordedSteps); ++i) {
    const StepRecord& s = r.steps[static_cast<std::size_t>(i)];
    std::snprintf(buf, sizeof buf,
                  "    %d: trigger %.3f s on the %s foot, T %.2f s, target (%+.3f, %+.3f) m; ",
                  i + 1, s.trigger_s, s.stance == model::Foot::kLeft ? "left" : "right",
                  s.step_time_s, s.target_W.x(), s.target_W.y());
    out += buf;
    if (s.touchdown_s >= 0.0) {
      std::snprintf(buf, sizeof buf,
                    "touchdown %.3f s, %.1f mm from the target, ICP %.1f mm %s the feet; ",
                    s.touchdown_s, 1e3 * s.landing_error_m, 1e3 * std::abs(s.icp_margin_m),
                    s.icp_margin_m >= 0.0 ? "inside" : "outside");
      out += buf;
    } else {
      out += "no touchdown; ";
    }
    out += step_plan_text(s) + "\n";
  }
  if (r.num_steps > kMaxRecordedSteps) {
    std::snprintf(buf, sizeof buf, "    (the first %d of %d steps)\n", kMaxRecordedSteps,
                  r.num_steps);
    out += buf;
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
  if (e.push_list) {
    out += push_lines(e, r);
  } else if (e.two_feet && r.push_start_s < 0.0) {
    add("  on two feet: the set-up ended before the push\n");
  } else if (e.two_feet) {
    add("  on two feet; push %.3f N s (%.2f J0; J0 %.3f, J1 %.3f N s) toward (%+.2f, %+.2f) at "
        "%.3f s for %.2f s\n",
        r.impulse_Ns, r.impulse_Ns / r.j0_Ns, r.j0_Ns, r.j1_Ns, e.pushes[0].direction_xy[0],
        e.pushes[0].direction_xy[1], r.push_start_s, e.pushes[0].duration_s);
  } else if (r.one_foot_reached_s < 0.0) {
    add("  one-foot balance never reached: no push\n");
  } else {
    add("  one-foot balance at %.3f s; push %.3f N s (%.2f J0; J0 %.3f, J1 %.3f N s) toward "
        "(%+.2f, %+.2f) at %.3f s for %.2f s\n",
        r.one_foot_reached_s, r.impulse_Ns, r.impulse_Ns / r.j0_Ns, r.j0_Ns, r.j1_Ns,
        e.pushes[0].direction_xy[0], e.pushes[0].direction_xy[1], r.push_start_s,
        e.pushes[0].duration_s);
  }
  if (r.triggered) {
    add("  trigger: %.3f s (%.3f s after %s started)\n", r.trigger_s, r.trigger_s - r.push_start_s,
        e.push_list ? "push 1" : "the push");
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
  out += step_lines(r);
  out += judgement_lines(e, r);
  return out;
}

}  // namespace icub::hil
