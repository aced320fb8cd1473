#include "hil/experiments/sim_command.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <numbers>
#include <ostream>
#include <stdexcept>
#include <vector>

#include "hil/experiments/csv_row.hpp"
#include "sim/sensors.hpp"

namespace icub::hil {
namespace {

// Corner k = 4 * foot + c: bit 0 of c selects x_max (toe), bit 1 y_max (left), as
// model::foot_corner() does.
std::string corner_name(int k) {
  std::string s = (k / 4 == 0) ? "l_" : "r_";
  s += (k & 1) ? "toe_" : "heel_";
  s += (k & 2) ? "left" : "right";
  return s;
}

std::vector<std::string> csv_columns() {
  std::vector<std::string> c = {"time_s",        "base_x_m", "base_y_m", "base_z_m",
                                "base_qx",       "base_qy",  "base_qz",  "base_qw",
                                "base_tilt_deg", "com_x_m",  "com_y_m",  "com_z_m"};
  auto per_joint = [&](const char* prefix, const char* unit) {
    for (int j = 0; j < model::kNumJoints; ++j) {
      c.push_back(std::string(prefix) + model::kJointNames[j] + unit);
    }
  };
  per_joint("q_", "_rad");
  per_joint("tau_cmd_", "_Nm");
  per_joint("tau_act_", "_Nm");
  for (const char* foot : {"l", "r"}) {
    for (const char* axis : {"x", "y", "z"})
      c.push_back(std::string(foot) + "_contact_f" + axis + "_N");
  }
  for (int k = 0; k < sim::kNumContacts; ++k) c.push_back("fn_" + corner_name(k) + "_N");
  for (int k = 0; k < sim::kNumContacts; ++k) c.push_back("slip_" + corner_name(k));
  c.push_back("max_penetration_m");
  for (const char* axis : {"x", "y", "z"}) c.push_back(std::string("push_f") + axis + "_N");
  for (const char* e :
       {"kinetic_J", "gravity_J", "pd_spring_J", "contact_spring_J", "joint_stop_J", "total_J"}) {
    c.push_back(e);
  }
  c.push_back("fallen");
  per_joint("enc_", "_rad");
  per_joint("vel_", "_radps");
  per_joint("trq_", "_Nm");
  for (const char* foot : {"l", "r"}) {
    for (const char* axis : {"x", "y", "z"}) c.push_back(std::string(foot) + "_ft_f" + axis + "_N");
    for (const char* axis : {"x", "y", "z"})
      c.push_back(std::string(foot) + "_ft_t" + axis + "_Nm");
  }
  for (const char* axis : {"x", "y", "z", "w"}) c.push_back(std::string("imu_q") + axis);
  for (const char* axis : {"x", "y", "z"}) c.push_back(std::string("imu_w") + axis + "_radps");
  for (const char* axis : {"x", "y", "z"}) c.push_back(std::string("imu_a") + axis + "_mps2");
  return c;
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
  sim::SensorModel sensors(runner.plant(), scenario.sensors);
  sim::SensorReadings readings;
  const double period = scenario.sim.period_s;
  const auto steps = static_cast<std::int64_t>(std::llround(duration_s / period));

  if (csv != nullptr) {
    const std::vector<std::string> columns = csv_columns();
    for (std::size_t i = 0; i < columns.size(); ++i) *csv << (i ? "," : "") << columns[i];
    *csv << '\n';
  }

  SimRunSummary summary;
  Row row(precision);
  const auto wall_start = std::chrono::steady_clock::now();
  std::int64_t next_progress_s = 1;
  for (std::int64_t n = 1; n <= steps; ++n) {
    runner.step();
    sensors.sample(runner.simulator(), readings);
    const sim::SimState& st = runner.simulator().state();

    if (csv != nullptr && n % every == 0) {
      const model::Data& d = runner.kinematics();
      row.clear();
      row.add(st.time_s);
      row.add_all(st.q.head<7>());
      row.add(std::acos(std::clamp(d.X_WB[0].R(2, 2), -1.0, 1.0)) * (180.0 / std::numbers::pi));
      row.add(d.p_WCom);
      row.add_all(st.q.tail<model::kNumJoints>());
      row.add_all(st.tau_command_Nm);
      row.add_all(st.tau_actuator_Nm);
      model::Vec3 f_foot[2] = {model::Vec3::Zero(), model::Vec3::Zero()};
      double max_pen = 0.0;
      for (int k = 0; k < sim::kNumContacts; ++k) {
        f_foot[k / 4] += st.contacts[k].force_W;
        max_pen = std::max(max_pen, st.contacts[k].penetration_m);
      }
      row.add(f_foot[0]);
      row.add(f_foot[1]);
      for (const sim::ContactPoint& c : st.contacts) row.add(c.force_W.z());
      for (const sim::ContactPoint& c : st.contacts) row.add(c.slipping ? 1.0 : 0.0);
      row.add(max_pen);
      row.add(st.push_force_W);
      const sim::EnergyTerms e = runner.energy();
      for (double x : {e.kinetic_J, e.gravity_J, e.pd_spring_J, e.contact_spring_J, e.joint_stop_J,
                       e.total_J}) {
        row.add(x);
      }
      row.add(runner.fall().fallen ? 1.0 : 0.0);
      row.add_all(readings.joint_position_rad);
      row.add_all(readings.joint_velocity_radps);
      row.add_all(readings.joint_torque_Nm);
      for (const sim::FtReading& ft : readings.foot_ft) {
        row.add(ft.force_N);
        row.add(ft.torque_Nm);
      }
      row.add_all(readings.imu.orientation_xyzw);
      row.add(readings.imu.angular_velocity_radps);
      row.add(readings.imu.linear_acceleration_mps2);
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
  return buf;
}

int sim_command(const SimCommandOptions& options, std::ostream& out, std::ostream& err) {
  try {
    if (options.every < 1) throw std::runtime_error("--every: expected an integer >= 1");
    if (options.precision < 1 || options.precision > 17) {
      throw std::runtime_error("--precision: expected an integer in 1..17");
    }
    if (options.duration_s < 0.0) throw std::runtime_error("--duration: expected a number > 0");
    const sim::Scenario scenario = sim::load_scenario(options.scenario_path);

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
    out << format_summary(options.scenario_path, summary) << '\n';
    if (csv) out << "CSV: " << options.csv_path << " (" << summary.rows << " rows)\n";
    return 0;
  } catch (const std::exception& e) {
    err << "icub-sil sim: error: " << e.what() << '\n';
    return 1;
  }
}

}  // namespace icub::hil
