#include "hil/experiments/sim_command.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <numbers>
#include <ostream>
#include <stdexcept>
#include <vector>

#include "firmware_if/yaml_reader.hpp"
#include "hil/experiments/csv_row.hpp"
#include "sim/scenario_dump.hpp"
#include "sim/sensors.hpp"
#include "sim/standing.hpp"

namespace icub::hil {
namespace {

// Corner k = 4 * foot + c: bit 0 of c selects x_max (toe), bit 1 y_max (left), as
// model::foot_corner() does.
constexpr std::array<const char*, sim::kNumContacts> kCornerNames = {
    "l_heel_right", "l_toe_right", "l_heel_left", "l_toe_left",
    "r_heel_right", "r_toe_right", "r_heel_left", "r_toe_left"};
static_assert(sim::kNumContacts == 8);

// One row of the simulator's CSV: the truth, the energies and the sensor readings.
struct SimCsvRecord {
  double time_s = 0.0;
  model::Vec3 base_p = model::Vec3::Zero();              // world, m
  Eigen::Vector4d base_q = Eigen::Vector4d(0, 0, 0, 1);  // x, y, z, w
  double base_tilt_deg = 0.0;
  model::Vec3 com = model::Vec3::Zero();
  model::JointVector q = model::JointVector::Zero();
  model::JointVector tau_cmd = model::JointVector::Zero();
  model::JointVector tau_act = model::JointVector::Zero();
  std::array<model::Vec3, 2> contact_f{};              // per foot, world, N
  std::array<double, sim::kNumContacts> fn{}, slip{};  // per corner: normal force, slipping
  double max_penetration_m = 0.0;
  model::Vec3 push_f = model::Vec3::Zero();
  double kinetic_J = 0.0, gravity_J = 0.0, pd_spring_J = 0.0, contact_spring_J = 0.0,
         joint_stop_J = 0.0, total_J = 0.0;
  double fallen = 0.0;
  model::JointVector enc = model::JointVector::Zero(), vel = model::JointVector::Zero(),
                     trq = model::JointVector::Zero();
  std::array<model::Vec3, 2> ft_f{}, ft_t{};  // per foot, sensor frame
  Eigen::Vector4d imu_q = Eigen::Vector4d(0, 0, 0, 1);
  model::Vec3 imu_w = model::Vec3::Zero(), imu_a = model::Vec3::Zero();
};

// The columns (hil/runtime/csv_columns.hpp): header and rows from this one list.
template <class V>
void visit_columns(V& v, const SimCsvRecord& r) {
  v.column("time_s", r.time_s);
  v.axes("base_", "xyz", "_m", r.base_p);
  v.axes("base_q", "xyzw", "", r.base_q);
  v.column("base_tilt_deg", r.base_tilt_deg);
  v.axes("com_", "xyz", "_m", r.com);
  v.joints("q_", "_rad", r.q);
  v.joints("tau_cmd_", "_Nm", r.tau_cmd);
  v.joints("tau_act_", "_Nm", r.tau_act);
  v.axes("l_contact_f", "xyz", "_N", r.contact_f[0]);
  v.axes("r_contact_f", "xyz", "_N", r.contact_f[1]);
  v.named("fn_", kCornerNames, "_N", r.fn);
  v.named("slip_", kCornerNames, "", r.slip);
  v.column("max_penetration_m", r.max_penetration_m);
  v.axes("push_f", "xyz", "_N", r.push_f);
  v.column("kinetic_J", r.kinetic_J);
  v.column("gravity_J", r.gravity_J);
  v.column("pd_spring_J", r.pd_spring_J);
  v.column("contact_spring_J", r.contact_spring_J);
  v.column("joint_stop_J", r.joint_stop_J);
  v.column("total_J", r.total_J);
  v.column("fallen", r.fallen);
  v.joints("enc_", "_rad", r.enc);
  v.joints("vel_", "_radps", r.vel);
  v.joints("trq_", "_Nm", r.trq);
  v.axes("l_ft_f", "xyz", "_N", r.ft_f[0]);
  v.axes("l_ft_t", "xyz", "_Nm", r.ft_t[0]);
  v.axes("r_ft_f", "xyz", "_N", r.ft_f[1]);
  v.axes("r_ft_t", "xyz", "_Nm", r.ft_t[1]);
  v.axes("imu_q", "xyzw", "", r.imu_q);
  v.axes("imu_w", "xyz", "_radps", r.imu_w);
  v.axes("imu_a", "xyz", "_mps2", r.imu_a);
}

// The row of the scenario's current state: truth, energies, sensor readings (runs crba for the
// energies: a logged row's cost).
void fill_record(sim::ScenarioRunner& runner, const sim::SensorReadings& readings,
                 SimCsvRecord& rec) {
  const sim::SimState& st = runner.simulator().state();
  const model::Data& d = runner.kinematics();
  rec.time_s = st.time_s;
  rec.base_p = st.q.head<3>();
  rec.base_q = st.q.segment<4>(3);
  rec.base_tilt_deg =
      std::acos(std::clamp(d.X_WB[0].R(2, 2), -1.0, 1.0)) * (180.0 / std::numbers::pi);
  rec.com = d.p_WCom;
  rec.q = st.q.tail<model::kNumJoints>();
  rec.tau_cmd = st.tau_command_Nm;
  rec.tau_act = st.tau_actuator_Nm;
  rec.contact_f = {model::Vec3::Zero(), model::Vec3::Zero()};
  rec.max_penetration_m = 0.0;
  for (int k = 0; k < sim::kNumContacts; ++k) {
    const sim::ContactPoint& c = st.contacts[k];
    rec.contact_f[static_cast<std::size_t>(k / 4)] += c.force_W;
    rec.max_penetration_m = std::max(rec.max_penetration_m, c.penetration_m);
    rec.fn[static_cast<std::size_t>(k)] = c.force_W.z();
    rec.slip[static_cast<std::size_t>(k)] = c.slipping ? 1.0 : 0.0;
  }
  rec.push_f = st.push_force_W;
  const sim::EnergyTerms e = runner.energy();
  rec.kinetic_J = e.kinetic_J;
  rec.gravity_J = e.gravity_J;
  rec.pd_spring_J = e.pd_spring_J;
  rec.contact_spring_J = e.contact_spring_J;
  rec.joint_stop_J = e.joint_stop_J;
  rec.total_J = e.total_J;
  rec.fallen = runner.fall().fallen ? 1.0 : 0.0;
  rec.enc = readings.joint_position_rad;
  rec.vel = readings.joint_velocity_radps;
  rec.trq = readings.joint_torque_Nm;
  for (std::size_t f = 0; f < 2; ++f) {
    rec.ft_f[f] = readings.foot_ft[f].force_N;
    rec.ft_t[f] = readings.foot_ft[f].torque_Nm;
  }
  rec.imu_q = readings.imu.orientation_xyzw;
  rec.imu_w = readings.imu.angular_velocity_radps;
  rec.imu_a = readings.imu.linear_acceleration_mps2;
}

using Row = CsvRow;

}  // namespace

SimRunSummary run_scenario(const sim::Scenario& scenario, double duration_s, int every,
                           int precision, std::ostream* csv, std::ostream* progress) {
  if (!(duration_s > 0.0)) duration_s = scenario.duration_s;
  if (every < 1) throw std::invalid_argument("run_scenario: every must be >= 1");
  if (precision < 1 || precision > 17)
    throw std::invalid_argument("run_scenario: precision must be in 1..17");

  sim::ScenarioRunner runner(scenario);
  sim::StandingConfig standing_config;
  standing_config.fall = scenario.fall;
  sim::StandingMonitor standing(standing_config);
  sim::SensorModel sensors(runner.plant(), scenario.sensors);
  sim::SensorReadings readings;
  const double period = scenario.sim.period_s;
  const auto steps = static_cast<std::int64_t>(std::llround(duration_s / period));

  if (csv != nullptr) *csv << csv_header<SimCsvRecord>() << '\n';

  SimRunSummary summary;
  Row row(precision);
  SimCsvRecord rec;
  const auto wall_start = std::chrono::steady_clock::now();
  std::int64_t next_progress_s = 1;
  for (std::int64_t n = 1; n <= steps; ++n) {
    runner.step();
    if (runner.simulator().divergence() != sim::Divergence::kNone) break;
    standing.update(runner.simulator(), runner.kinematics());
    sensors.sample(runner.simulator(), readings);
    const sim::SimState& st = runner.simulator().state();

    if (csv != nullptr && n % every == 0) {
      fill_record(runner, readings, rec);
      row.clear();
      visit_columns(row, rec);
      *csv << row.text() << '\n';
      ++summary.rows;
    }

    // One progress line per simulated second.
    if (progress != nullptr && st.time_s + 0.5 * period >= static_cast<double>(next_progress_s)) {
      const model::Data& d = runner.kinematics();
      double fz = 0.0;
      for (const sim::ContactPoint& c : st.contacts) fz += c.force_W.z();
      char line[256];
      std::snprintf(line, sizeof line,
                    "[sim] t %6.3f s  base z %.4f m  CoM (%+.4f, %+.4f, %.4f) m  sum fz %7.2f N  "
                    "max penetration %.3f mm%s\n",
                    st.time_s, st.q[2], d.p_WCom.x(), d.p_WCom.y(), d.p_WCom.z(), fz,
                    runner.max_penetration_m() * 1e3, runner.fall().fallen ? "  FALLEN" : "");
      *progress << line << std::flush;
      ++next_progress_s;
    }
  }
  if (csv != nullptr) csv->flush();

  const std::chrono::duration<double> wall = std::chrono::steady_clock::now() - wall_start;
  summary.steps = steps;
  summary.simulated_s = runner.simulator().state().time_s;
  summary.wall_s = wall.count();
  summary.real_time_factor = summary.wall_s > 0.0 ? summary.simulated_s / summary.wall_s : 0.0;
  summary.max_penetration_m = runner.max_penetration_m();
  summary.fall = runner.fall();
  summary.fall_time_s = runner.fall_time_s();
  summary.standing = standing.status();
  summary.standing_config = standing_config;
  summary.divergence = runner.simulator().divergence();
  summary.diverged_at_s = runner.simulator().diverged_at_s();
  return summary;
}

std::string format_summary(const std::string& source, const SimRunSummary& s) {
  char buf[512];
  std::string fall = "no";
  if (s.fall.fallen) {
    char f[160];
    std::snprintf(f, sizeof f, "yes (%s at %.3f s%s%s)", sim::to_string(s.fall.reason),
                  s.fall_time_s, s.fall.body >= 0 ? ", body " : "",
                  s.fall.body >= 0 ? model::generated::kBodies[s.fall.body].name : "");
    fall = f;
  }
  std::snprintf(buf, sizeof buf,
                "%s: %.3f s simulated in %.2f s (real-time factor %.1f), max penetration %.3f mm, "
                "fall detected: %s",
                source.c_str(), s.simulated_s, s.wall_s, s.real_time_factor,
                s.max_penetration_m * 1e3, fall.c_str());
  return std::string(buf) +
         "; at the end: " + sim::describe_standing(s.standing, s.standing_config);
}

int sim_command(const SimCommandOptions& options, std::ostream& out, std::ostream& err) {
  try {
    if (options.every < 1) throw std::runtime_error("--every: expected an integer >= 1");
    if (options.precision < 1 || options.precision > 17) {
      throw std::runtime_error("--precision: expected an integer in 1..17");
    }
    if (options.duration_s < 0.0) throw std::runtime_error("--duration: expected a number > 0");
    sim::Scenario scenario = sim::load_scenario(options.scenario_path);
    for (std::size_t i = 0; i < scenario.pushes.size() && options.duration_s > 0.0; ++i) {
      const sim::Push& p = scenario.pushes[i].push;
      if (p.start_s + p.duration_s > options.duration_s) {
        throw std::runtime_error("--duration: expected a run to the end of every push, got " +
                                 yaml::format_number(options.duration_s) + " s (pushes[" +
                                 std::to_string(i) + "] of " + options.scenario_path + " ends at " +
                                 yaml::format_number(p.start_s + p.duration_s) + " s)");
      }
    }

    if (options.print_config) {
      if (options.duration_s > 0.0) scenario.duration_s = options.duration_s;
      out << sim::scenario_yaml(scenario);
      return 0;
    }
    std::unique_ptr<std::ofstream> csv;
    if (!options.csv_path.empty()) {
      csv = std::make_unique<std::ofstream>(options.csv_path, std::ios::binary | std::ios::trunc);
      if (!*csv)
        throw std::runtime_error(options.csv_path + ": cannot open the CSV file for writing");
    }
    const SimRunSummary summary =
        run_scenario(scenario, options.duration_s, options.every, options.precision, csv.get(),
                     options.progress ? &err : nullptr);
    if (csv) {
      csv->close();
      if (!*csv) throw std::runtime_error(options.csv_path + ": error while writing the CSV file");
    }
    if (summary.divergence != sim::Divergence::kNone) {
      if (csv) out << "CSV: " << options.csv_path << " (" << summary.rows << " rows)\n";
      throw std::runtime_error(options.scenario_path + ": the simulation diverged at t = " +
                               yaml::format_number(summary.diverged_at_s) + " s (" +
                               sim::to_string(summary.divergence) + ")");
    }
    out << format_summary(options.scenario_path, summary) << '\n';
    if (csv) out << "CSV: " << options.csv_path << " (" << summary.rows << " rows)\n";
    return 0;
  } catch (const std::exception& e) {
    err << "icub-sil sim: error: " << e.what() << '\n';
    return 1;
  }
}

}  // namespace icub::hil
