// Several pushes in one experiment (experiment.pushes, hil/experiments/push_experiment.hpp): each
// timing read, the errors with file, line and field, the dump reading back as itself; closed loop
// in process: the paper's push, a push during the swing and one after the touchdown, each applied
// at its time and the run judged after the last; a push whose event never comes is an error;
// overlapping pushes add; a push on a frame of interest is the same run as its point given on the
// frame's body.
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "firmware_if/yaml_reader.hpp"
#include "hil/experiments/push_experiment.hpp"
#include "hil/experiments/push_recovery_command.hpp"
#include "model/model.hpp"

namespace icub::hil {
namespace {

std::string paper_text() {
  std::ifstream f(std::string(ICUB_HIL_SCENARIO_DIR) + "/paper_push_recovery.yaml");
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// The paper's experiment with its push: replaced by a pushes: list (each line an entry).
std::string with_pushes(const std::string& entries) {
  std::string text = paper_text();
  const std::size_t from = text.find("  push:\n");
  const std::size_t to = text.find("  stepping:");
  EXPECT_NE(from, std::string::npos);
  EXPECT_NE(to, std::string::npos);
  return text.substr(0, from) + "  pushes:\n" + entries + text.substr(to);
}

// The paper's push, as a list entry.
constexpr const char* kPaperPush = "    - {after_one_foot_s: 1.35, j0_fraction: 1.8}\n";

std::string message_of(const std::string& text) {
  try {
    parse_push_experiment(text, "e.yaml");
  } catch (const std::runtime_error& ex) {
    return ex.what();
  }
  return "";
}

TEST(PushList, ReadsEachTiming) {
  const PushExperiment e = parse_push_experiment(
      "experiment:\n  pushes:\n"
      "    - {at_s: 0.25, impulse_Ns: 2, direction: [1, 0]}\n"
      "    - {after_one_foot_s: 1.35}\n"
      "    - {after_trigger_s: 0.2, trigger: 2, j0_fraction: 0.5, duration_s: 0.05}\n"
      "    - {after_touchdown_s: 1, link: imu_frame, point_m: [0.01, 0.02, 0.03]}\n"
      "    - {after_trigger_s: 0}\n",
      "e.yaml");
  ASSERT_TRUE(e.push_list);
  ASSERT_EQ(e.pushes.size(), 5u);
  EXPECT_EQ(e.pushes[0].timing, PushTiming::kAt);
  EXPECT_EQ(e.pushes[0].delay_s, 0.25);
  EXPECT_EQ(e.pushes[0].impulse_Ns, 2.0);
  EXPECT_EQ(e.pushes[0].j0_fraction, 0.0);
  EXPECT_EQ(e.pushes[0].direction_xy[0], 1.0);
  EXPECT_EQ(e.pushes[1].timing, PushTiming::kAfterOneFoot);
  EXPECT_EQ(e.pushes[1].delay_s, 1.35);
  EXPECT_EQ(e.pushes[1].j0_fraction, 1.8);  // push:'s defaults
  EXPECT_EQ(e.pushes[2].timing, PushTiming::kAfterTrigger);
  EXPECT_EQ(e.pushes[2].event, 2);
  EXPECT_EQ(e.pushes[2].delay_s, 0.2);
  EXPECT_EQ(e.pushes[2].duration_s, 0.05);
  EXPECT_EQ(e.pushes[3].timing, PushTiming::kAfterTouchdown);
  EXPECT_EQ(e.pushes[3].event, 1);  // the first by default
  EXPECT_EQ(e.pushes[3].link, "imu_frame");
  EXPECT_EQ(e.pushes[3].body, model::icub_model().frame_body[model::index(model::Frame::kImu)]);
  EXPECT_EQ(e.pushes[4].event, 1);
  EXPECT_EQ(push_event_name(e.pushes[2]), "trigger 2");
  EXPECT_EQ(push_event_name(e.pushes[3]), "touchdown 1");
  // push: is one push after one-foot balance, as before.
  const PushExperiment single = parse_push_experiment(paper_text(), "paper.yaml");
  EXPECT_FALSE(single.push_list);
  ASSERT_EQ(single.pushes.size(), 1u);
  EXPECT_EQ(single.pushes[0].timing, PushTiming::kAfterOneFoot);
}

TEST(PushList, ErrorsNameTheFileLineAndField) {
  const std::string head = "experiment:\n  pushes:\n";
  EXPECT_EQ(message_of("experiment:\n  push: {}\n  pushes: [{at_s: 1}]\n"),
            "e.yaml:3:11: experiment.pushes: found both push and pushes, expected one of them");
  EXPECT_NE(message_of("experiment:\n  pushes:\n    - {at_s: 1, bound_fraction: 0.8, "
                       "impulse_Ns: 2}\n")
                .find("experiment.pushes[0]: found more than one of j0_fraction, bound_fraction "
                      "and impulse_Ns, expected one of them"),
            std::string::npos);
  EXPECT_NE(message_of("experiment:\n  pushes:\n    - {at_s: 1, bound_fraction: 0}\n")
                .find("experiment.pushes[0].bound_fraction"),
            std::string::npos);
  EXPECT_EQ(message_of("experiment:\n  pushes: []\n"),
            "e.yaml:2:11: experiment.pushes: found a list of 0 items, expected a list of 1 to 16 "
            "push maps");
  std::string seventeen = head;
  for (int i = 0; i < 17; ++i) seventeen += "    - {at_s: 1}\n";
  EXPECT_EQ(message_of(seventeen),
            "e.yaml:3:5: experiment.pushes: found a list of 17 items, expected a list of 1 to 16 "
            "push maps");
  EXPECT_EQ(message_of("experiment:\n  pushes: {at_s: 1}\n"),
            "e.yaml:2:11: experiment.pushes: found a map, expected a list of 1 to 16 push maps");
  EXPECT_EQ(message_of(head + "    - {at_s: 1}\n    - {at_s: 1, after_touchdown_s: 2}\n"),
            "e.yaml:4:36: experiment.pushes[1].after_touchdown_s: found both at_s and "
            "after_touchdown_s, expected one timing: at_s, after_one_foot_s, after_trigger_s or "
            "after_touchdown_s");
  EXPECT_EQ(message_of(head + "    - {impulse_Ns: 2}\n"),
            "e.yaml:3:7: experiment.pushes[0]: found a push without a timing, expected one of "
            "at_s, after_one_foot_s, after_trigger_s or after_touchdown_s");
  EXPECT_EQ(message_of(head + "    - {at_s: 1, fource_N: 2}\n"),
            "e.yaml:3:17: experiment.pushes[0].fource_N: found unknown key 'fource_N', expected "
            "one of at_s, after_one_foot_s, after_trigger_s, trigger, after_touchdown_s, "
            "touchdown, j0_fraction, bound_fraction, impulse_Ns, duration_s, direction, link, "
            "point_m");
  EXPECT_EQ(message_of(head + "    - {after_touchdown_s: -1}\n"),
            "e.yaml:3:27: experiment.pushes[0].after_touchdown_s: found '-1', expected a number "
            "in [0, 3600] s");
  EXPECT_EQ(message_of(head + "    - {after_trigger_s: .inf}\n"),
            "e.yaml:3:25: experiment.pushes[0].after_trigger_s: found '.inf', expected a number "
            "in [0, 3600] s");
  EXPECT_EQ(message_of(head + "    - {after_touchdown_s: 1, touchdown: 0}\n"),
            "e.yaml:3:41: experiment.pushes[0].touchdown: found '0', expected an integer in [1, "
            "100]");
  EXPECT_EQ(message_of(head + "    - {after_touchdown_s: 1, trigger: 2}\n"),
            "e.yaml:3:39: experiment.pushes[0].trigger: found trigger with after_touchdown_s, "
            "expected trigger only with after_trigger_s");
  EXPECT_EQ(
      message_of(head + "    - {at_s: 1}\n    - {at_s: 2, link: nose}\n")
          .rfind("e.yaml:4:23: experiment.pushes[1].link: found 'nose', expected a body (", 0),
      0u);
  // Each push is applied whole: a sub-step long, over by the run's end.
  EXPECT_EQ(message_of(head + "    - {at_s: 1}\n    - {at_s: 2, duration_s: 0.0001}\n"),
            "e.yaml:4:29: experiment.pushes[1].duration_s: found 0.0001 s, expected at least one "
            "physics sub-step, sim.period_s / sim.substeps = 0.00025 s");
  EXPECT_EQ(
      message_of(head + "    - {at_s: 1}\n    - {at_s: 29.95}\n"),
      "e.yaml:1:1: experiment.max_duration_s: found 30 s, expected a run long enough for push 2 "
      "to end, > 30.05 s (pushes[1].at_s + pushes[1].duration_s)");
  EXPECT_EQ(message_of("experiment:\n  max_duration_s: 3\n  pushes:\n"
                       "    - {after_touchdown_s: 3}\n"),
            "e.yaml:2:19: experiment.max_duration_s: found 3 s, expected a run long enough for "
            "push 1 to end, > 3.1 s (pushes[0].after_touchdown_s + pushes[0].duration_s)");
  // push: keeps its keys: the event timings are the list's, at_s is the two-feet stance's.
  EXPECT_EQ(message_of("experiment:\n  push: {after_trigger_s: 1}\n")
                .rfind("e.yaml:2:10: experiment.push.after_trigger_s: found unknown key "
                       "'after_trigger_s'",
                       0),
            0u);
  EXPECT_EQ(message_of("experiment:\n  push: {at_s: 1}\n")
                .rfind("e.yaml:2:16: experiment.push.at_s: found at_s on one foot", 0),
            0u);
}

// --print-config: a pushes list dumps as a list, and the dump reads back as itself (its
// experiment and plant sections); a push on a frame of interest keeps the frame and its point.
TEST(PushList, TheDumpReadsBackAsItself) {
  for (const std::string& text :
       {paper_text(),
        with_pushes(std::string(kPaperPush) +
                    "    - {at_s: 0.25, impulse_Ns: 2.5, direction: [3, 4], duration_s: 0.2}\n"
                    "    - {after_trigger_s: 0.1, trigger: 3, j0_fraction: 0.3}\n"
                    "    - {after_touchdown_s: 1, bound_fraction: 0.8}\n"
                    "    - {after_touchdown_s: 1, touchdown: 2, impulse_Ns: 3, link: imu_frame, "
                    "point_m: [0.01, 0.02, 0.03]}\n")}) {
    const PushExperiment e = parse_push_experiment(text, "e.yaml");
    const std::string dump = experiment_yaml(e);
    // Without its controller: section, which repeats the experiment's stepping keys (a file gives
    // one or the other) and here holds the defaults.
    const std::size_t from = dump.find("\ncontroller:\n"), to = dump.find("\nsim:\n");
    ASSERT_TRUE(from != std::string::npos && to != std::string::npos && from < to) << dump;
    const std::string without_controller = dump.substr(0, from + 1) + dump.substr(to + 1);
    EXPECT_EQ(experiment_yaml(parse_push_experiment(without_controller, "dump.yaml")), dump);
    EXPECT_NE(dump.find(e.push_list ? "\n  pushes:\n    - after_one_foot_s: 1.35\n"
                                    : "\n  push:\n    after_one_foot_s: 1.35\n"),
              std::string::npos)
        << dump;
    if (!e.push_list) continue;
    for (const char* part :
         {"\n    - at_s: 0.25\n      impulse_Ns: 2.5\n      duration_s: 0.2\n"
          "      direction: [0.6, 0.8]\n",
          "\n    - after_trigger_s: 0.1\n      trigger: 3\n      j0_fraction: 0.3\n",
          "\n    - after_touchdown_s: 1\n      touchdown: 1\n      bound_fraction: 0.8\n",
          "\n    - after_touchdown_s: 1\n      touchdown: 2\n      impulse_Ns: 3\n",
          "\n      link: \"imu_frame\"\n      point_m: [0.01, 0.02, 0.03]\n"}) {
      EXPECT_NE(dump.find(part), std::string::npos) << part << " not in\n" << dump;
    }
  }
}

// stance: two_feet: no one-foot balance, the push timed at_s on two feet; the dump reads back as
// itself; a push after one-foot balance (given or the default), one_foot_at_s and at_s on one
// foot are refused; closed loop, 14 N s forward at 2 s (about balancing alone's limit on two
// feet) is recovered by one step after the weight shift.
TEST(PushList, TheTwoFeetStance) {
  const std::string text =
      "experiment:\n  stance: two_feet\n  push: {at_s: 2, impulse_Ns: 14, direction: [1, 0]}\n"
      "  step_time_s: 0.3\n  max_duration_s: 12\n";
  const PushExperiment e = parse_push_experiment(text, "e.yaml");
  EXPECT_TRUE(e.two_feet);
  EXPECT_FALSE(e.push_list);
  EXPECT_EQ(e.pushes.at(0).timing, PushTiming::kAt);
  EXPECT_DOUBLE_EQ(e.pushes.at(0).delay_s, 2.0);
  const std::string dump = experiment_yaml(e);
  EXPECT_NE(dump.find("\n  stance: two_feet\n"), std::string::npos) << dump;
  EXPECT_NE(dump.find("\n  push:\n    at_s: 2\n"), std::string::npos) << dump;
  EXPECT_EQ(dump.find("one_foot_at_s"), std::string::npos) << dump;
  const std::size_t from = dump.find("\ncontroller:\n"), to = dump.find("\nsim:\n");
  ASSERT_TRUE(from != std::string::npos && to != std::string::npos && from < to) << dump;
  const std::string without_controller = dump.substr(0, from + 1) + dump.substr(to + 1);
  const PushExperiment back = parse_push_experiment(without_controller, "dump.yaml");
  EXPECT_TRUE(back.two_feet);
  EXPECT_EQ(experiment_yaml(back), dump);

  EXPECT_NE(message_of("experiment:\n  stance: two_feet\n  push: {after_one_foot_s: 1}\n")
                .find("e.yaml:3:28: experiment.push.after_one_foot_s: found a push after one-foot "
                      "balance with stance two_feet, expected a push timed at_s"),
            std::string::npos)
      << message_of("experiment:\n  stance: two_feet\n  push: {after_one_foot_s: 1}\n");
  EXPECT_NE(message_of("experiment:\n  stance: two_feet\n")
                .find("experiment.push: found the default push (after one-foot balance) with "
                      "stance two_feet"),
            std::string::npos);
  EXPECT_NE(message_of("experiment:\n  stance: two_feet\n  pushes:\n    - {at_s: 1}\n"
                       "    - {after_one_foot_s: 1}\n")
                .find("e.yaml:5:26: experiment.pushes[1].after_one_foot_s: found a push after "
                      "one-foot balance with stance two_feet"),
            std::string::npos);
  EXPECT_NE(message_of("experiment:\n  stance: two_feet\n  one_foot_at_s: 1\n"
                       "  push: {at_s: 1}\n")
                .find("e.yaml:3:18: experiment.one_foot_at_s"),
            std::string::npos);
  EXPECT_NE(message_of("experiment:\n  push: {at_s: 1}\n")
                .find("e.yaml:2:16: experiment.push.at_s: found at_s on one foot"),
            std::string::npos);
  EXPECT_NE(message_of("experiment:\n  stance: two_feet\n  push: {at_s: 1, after_one_foot_s: 1}\n")
                .find("experiment.push.at_s: found both after_one_foot_s and at_s"),
            std::string::npos);

  const PushResult r = run_push_experiment(e, nullptr, nullptr);
  std::printf("%s", format_push_result(e, r).c_str());
  EXPECT_TRUE(r.push_applied);
  EXPECT_NEAR(r.push_start_s, 2.0, 1e-9);
  EXPECT_LT(r.one_foot_reached_s, 0.0);
  EXPECT_EQ(r.num_steps, 1);
  EXPECT_TRUE(r.recovered);
  EXPECT_GT(r.j1_Ns, r.j0_Ns);
  EXPECT_GT(r.j2_Ns, r.j1_Ns);
}

// The paper's push, then 1 N s forward 0.2 s into the swing and 3 N s forward 1 s after the
// touchdown (on two feet the controller takes 11 N s there and falls at 12 N s; the swing's push
// is recovered up to 9 N s at least): each applied at its time, the run judged 3 s after the last.
TEST(PushList, PushesDuringTheSwingAndAfterTheTouchdownAreRecovered) {
  const PushExperiment e = parse_push_experiment(
      with_pushes(std::string(kPaperPush) +
                  "    - {after_trigger_s: 0.2, impulse_Ns: 1, direction: [1, 0]}\n"
                  "    - {after_touchdown_s: 1, impulse_Ns: 3, direction: [1, 0]}\n"),
      "three.yaml");
  const PushResult r = run_push_experiment(e, nullptr, nullptr);
  const std::string summary = format_push_result(e, r);
  std::printf("%s", summary.c_str());
  ASSERT_EQ(r.num_pushes, 3);
  EXPECT_EQ(r.pushes_applied, 3);
  const double period = 1e-3;
  const AppliedPush &first = r.pushes[0], &swing = r.pushes[1], &late = r.pushes[2];
  ASSERT_TRUE(first.applied && swing.applied && late.applied);
  EXPECT_NEAR(first.start_s, r.one_foot_reached_s + 1.35, 1.5 * period);
  EXPECT_EQ(first.start_s, r.push_start_s);  // push 1 is the one the bounds are for
  EXPECT_NEAR(first.impulse_Ns, 1.8 * r.j0_Ns, 1e-12);
  EXPECT_EQ(swing.event_s, r.trigger_s);
  EXPECT_NEAR(swing.start_s, r.trigger_s + 0.2, 1.5 * period);
  EXPECT_LT(swing.start_s, r.touchdown_s);
  EXPECT_EQ(swing.feet, 1) << "on the left foot during the swing";
  EXPECT_EQ(late.event_s, r.touchdown_s);
  EXPECT_NEAR(late.start_s, r.touchdown_s + 1.0, 1.5 * period);
  EXPECT_DOUBLE_EQ(late.end_s, late.start_s + 0.1);
  EXPECT_EQ(late.impulse_Ns, 3.0);
  EXPECT_EQ(late.direction_xy[0], 1.0);
  EXPECT_EQ(late.feet, 3) << "on both feet after the touchdown";
  EXPECT_GT(late.icp_margin_m, 0.0);
  EXPECT_EQ(r.pushes_end_s, late.end_s);
  ASSERT_TRUE(r.judged);
  EXPECT_NEAR(r.judged_at_s, late.end_s + 3.0, 1.5 * period) << "after the last push's end";
  EXPECT_TRUE(r.recovered) << recovery_failure_names(r.recovery_failures);
  EXPECT_EQ(push_missed(e, r), -1);
  for (const char* line : {"\n  push 1: ", " (1.80 J0; J0 ", "(1.350 s after one-foot balance)\n",
                           "\n  push 2: ", "(0.200 s after trigger 1); ICP ", " the left foot; that support's J0 ",
                           "\n  push 3: 3.000 N s toward "
                           "(+1.00, +0.00) at ",
                           "(1.000 s after touchdown 1); ICP ", "inside both feet; that support's J0 ",
                           "3.0 s after the last push's end"}) {
    EXPECT_NE(summary.find(line), std::string::npos) << line;
  }
}

// A push waiting for a second touchdown the run never has: not applied, and the run is an error
// (never a recovery), from the runner and from the command.
TEST(PushList, APushWhoseEventNeverComesIsAnError) {
  const std::string text =
      with_pushes(std::string(kPaperPush) +
                  "    - {after_touchdown_s: 1, touchdown: 2, impulse_Ns: 3, direction: [1, 0]}\n");
  const PushExperiment e = parse_push_experiment(text, "missed.yaml");
  const PushResult r = run_push_experiment(e, nullptr, nullptr);
  std::printf("%s", format_push_result(e, r).c_str());
  ASSERT_TRUE(r.pushes[0].applied);
  EXPECT_TRUE(r.touched_down);
  EXPECT_FALSE(r.pushes[1].applied);
  EXPECT_LT(r.pushes[1].event_s, 0.0);
  EXPECT_FALSE(r.recovered);
  EXPECT_NE(r.recovery_failures & kRecoveryPushMissed, 0u);
  std::string why;
  EXPECT_EQ(push_missed(e, r, &why), 1);
  EXPECT_EQ(why, "push 2 never applied: its event (touchdown 2) did not happen");
  EXPECT_NE(format_push_result(e, r).find("\n  push 2 (1.000 s after touchdown 2): not applied, "
                                          "its event did not happen\n"),
            std::string::npos);

  const std::string path = testing::TempDir() + "push_list_missed.yaml";
  std::ofstream(path) << text;
  PushRecoveryOptions o;
  o.experiment_path = path;
  o.transport = "direct";
  o.progress = false;
  std::ostringstream out, err;
  EXPECT_EQ(push_recovery_command(o, out, err), 2);
  EXPECT_EQ(err.str(),
            "icub-sil push-recovery: error: push 2 never applied: its event "
            "(touchdown 2) did not happen\n");
  // The command line's impulse is for one push.
  o.push_j0_fraction = 1.0;
  o.print_config = true;
  err.str("");
  EXPECT_EQ(push_recovery_command(o, out, err), 2);
  EXPECT_EQ(err.str(),
            "icub-sil push-recovery: error: --push-j0: the experiment has 2 pushes "
            "(experiment.pushes): give each one's impulse in the file\n");
}

// Pushes overlapping in time add their forces: two halves at once are the whole, to the bit.
TEST(PushList, OverlappingPushesAdd) {
  auto csv_of = [](const std::string& pushes) {
    const PushExperiment e = parse_push_experiment(
        "experiment:\n  one_foot_at_s: 10\n  pushes:\n" + pushes, "overlap.yaml");
    std::ostringstream csv;
    const PushResult r = run_push_experiment(e, &csv, nullptr);
    EXPECT_EQ(r.pushes_applied, r.num_pushes);
    EXPECT_TRUE(r.judged);
    return csv.str();
  };
  const std::string whole = csv_of("    - {at_s: 0.2, impulse_Ns: 3, direction: [1, 0]}\n");
  const std::string halves = csv_of(
      "    - {at_s: 0.2, impulse_Ns: 1.5, direction: [1, 0]}\n"
      "    - {at_s: 0.2, impulse_Ns: 1.5, direction: [1, 0]}\n");
  EXPECT_GT(whole.size(), 1000u);
  EXPECT_TRUE(whole == halves) << "the two runs differ";
}

// A push on a frame of interest lands at the file's point in that frame: the run is, bit for bit,
// the one with the same point given on the frame's body in the body's URDF frame (the point
// computed here from the model).
TEST(PushList, APushOnAFrameIsThePushAtItsPointOnTheBody) {
  const model::Model& m = model::icub_model();
  const int f = model::index(model::Frame::kImu);
  const int body = m.frame_body[static_cast<std::size_t>(f)];
  const model::Vec3 p_F(0.01, 0.02, 0.03);
  const model::Vec3 p_B =
      m.R_BA[static_cast<std::size_t>(body)] * m.X_AF[static_cast<std::size_t>(f)].act(p_F);
  auto point = [](const model::Vec3& p) {
    return "[" + yaml::format_number(p.x()) + ", " + yaml::format_number(p.y()) + ", " +
           yaml::format_number(p.z()) + "]";
  };
  auto run = [&](const std::string& link, const model::Vec3& p, PushExperiment* out) {
    const PushExperiment e = parse_push_experiment(
        with_pushes(std::string(kPaperPush) +
                    "    - {after_touchdown_s: 1, impulse_Ns: 3, direction: [1, 0], link: " + link +
                    ", point_m: " + point(p) + "}\n"),
        "frame.yaml");
    *out = e;
    std::ostringstream csv;
    const PushResult r = run_push_experiment(e, &csv, nullptr);
    EXPECT_TRUE(r.pushes[1].applied);
    EXPECT_TRUE(r.recovered);
    return csv.str();
  };
  PushExperiment on_frame, on_body;
  const std::string frame_csv = run("imu_frame", p_F, &on_frame);
  const std::string body_csv = run(model::generated::kBodies[body].name, p_B, &on_body);
  EXPECT_EQ(on_frame.pushes[1].body, body);
  EXPECT_EQ(on_body.pushes[1].body, body);
  EXPECT_TRUE(on_frame.pushes[1].point_B_m == on_body.pushes[1].point_B_m);
  EXPECT_FALSE(p_B.isApprox(p_F)) << "the frame is not its body's origin";
  EXPECT_TRUE(frame_csv == body_csv) << "the two runs differ";
  // The dump keeps the frame and the file's point.
  EXPECT_NE(experiment_yaml(on_frame).find("link: \"imu_frame\"\n      point_m: [0.01, 0.02, "
                                           "0.03]\n"),
            std::string::npos);
}

}  // namespace
}  // namespace icub::hil
