// The default topology's nine virtual buses with the host's RobotInterface on one side and the
// simulator's virtual boards on the other, stepped in lockstep cycles: the boards' frames at the
// cycle start, the host at 0.7 ms (start-up, run or shut-down step), the setpoints, the boards
// taking them at the cycle's end. Fixed sensor readings (no simulator). Shared by
// tests/firmware_if/robot_interface_test.cpp and tests/bench/can_bench.cpp. Set-up allocates;
// cycle() does not.
#pragma once

#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "control/command.hpp"
#include "control/sensor_state.hpp"
#include "firmware_if/robot_interface.hpp"
#include "firmware_if/topology.hpp"
#include "firmware_if/virtual_bus.hpp"
#include "hil/sil/virtual_boards.hpp"
#include "model/model.hpp"
#include "sim/sensors.hpp"

namespace icub::testing {

using firmware_if::BoardConfig;
using firmware_if::CanTransport;
using firmware_if::default_topology;
using firmware_if::RobotInterface;
using firmware_if::SequenceStatus;
using firmware_if::StartupConfig;
using firmware_if::Topology;
using firmware_if::VirtualBus;
using firmware_if::VirtualBusPort;

inline constexpr double kPeriod = 0.001;
inline constexpr std::int64_t kReadAt_ns = 700000;  // the host reads 0.7 ms into each cycle

// The default topology's nine buses, a host port on each, a port per board.
struct CanRig {
  Topology topology = default_topology();
  std::vector<std::unique_ptr<VirtualBus>> buses;
  std::vector<std::unique_ptr<VirtualBusPort>> ports;
  std::vector<CanTransport*> host_ports, board_ports;
  std::unique_ptr<RobotInterface> host;
  std::unique_ptr<hil::VirtualBoardSet> boards;
  sim::SensorReadings readings;
  control::SensorState state;
  control::Command command;
  std::int64_t tick = 0;

  explicit CanRig(const hil::VirtualBoardParams& params = {}, const StartupConfig& startup = {}) {
    for (std::size_t b = 0; b < topology.buses.size(); ++b) {
      buses.push_back(std::make_unique<VirtualBus>());
      ports.push_back(std::make_unique<VirtualBusPort>(*buses.back(), "host"));
      host_ports.push_back(ports.back().get());
    }
    for (std::size_t b = 0; b < topology.buses.size(); ++b) {
      for (const BoardConfig& c : topology.buses[b].boards) {
        ports.push_back(std::make_unique<VirtualBusPort>(*buses[b], c.name));
        board_ports.push_back(ports.back().get());
      }
    }
    host = std::make_unique<RobotInterface>(topology, host_ports, startup);
    boards =
        std::make_unique<hil::VirtualBoardSet>(topology, board_ports, model::icub_model(), params);
    const model::Model& m = model::icub_model();
    for (int j = 0; j < model::kNumJoints; ++j) {
      // Inside every joint's limits (the host's plausibility checks reject readings beyond).
      readings.joint_position_rad[j] = 0.5 * (m.q_lower_rad[j] + m.q_upper_rad[j]) + 0.01 * (j + 1);
      readings.joint_velocity_radps[j] = -0.02 * j;
      readings.joint_torque_Nm[j] = 0.5 * j - 3.0;
    }
    readings.foot_ft[0].force_N = model::Vec3(1.5, -2.0, 160.0);
    readings.foot_ft[0].torque_Nm = model::Vec3(0.3, -0.4, 0.05);
    readings.foot_ft[1].force_N = model::Vec3(-1.0, 2.5, 165.0);
    readings.foot_ft[1].torque_Nm = model::Vec3(-0.2, 0.1, -0.02);
    readings.imu.orientation_xyzw = Eigen::Vector4d(0.0, 0.0, std::sin(0.1), std::cos(0.1));
    readings.imu.angular_velocity_radps = model::Vec3(0.01, -0.02, 0.03);
    readings.imu.linear_acceleration_mps2 = model::Vec3(0.1, 0.0, 9.81);
  }

  double now() const { return static_cast<double>(tick) * kPeriod; }

  // One cycle: the boards' frames, the host at 0.7 ms (start-up, run, or shut-down step), the
  // setpoints, the boards take them at the end of the cycle.
  enum class Host { kStartup, kRun, kShutdown, kNone };
  SequenceStatus cycle(Host what = Host::kRun, bool write = true, bool supported = false) {
    const double t = now();
    const std::int64_t t_ns = tick * 1000000;
    boards->send(t, readings);
    for (auto& b : buses) b->advance_to(t_ns + kReadAt_ns);
    SequenceStatus s = SequenceStatus::kDone;
    switch (what) {
      case Host::kStartup:
        s = host->startup_step(t);
        break;
      case Host::kRun:
        host->read(t, state);
        break;
      case Host::kShutdown:
        s = host->shutdown_step(t, supported);
        break;
      case Host::kNone:
        break;
    }
    if (write) host->write(command);
    ++tick;
    for (auto& b : buses) b->advance_to(tick * 1000000);
    boards->receive(now());
    return s;
  }

  // Runs start-up to its end; returns the cycles it took (or -1 on failure).
  int start() {
    for (int k = 0; k < 1000; ++k) {
      const SequenceStatus s = cycle(Host::kStartup);
      if (s == SequenceStatus::kDone) return k + 1;
      if (s == SequenceStatus::kFailed) return -1;
    }
    return -1;
  }
};

}  // namespace icub::testing
