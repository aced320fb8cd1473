// firmware_if/robot_interface.hpp against hil/sil/virtual_boards.hpp over the virtual buses of the
// default topology: start-up, full cycles (frames in the expected order and wire times, values
// through the codec), the setpoint watchdog, a missing or incompatible board at start-up, a
// silent board and a fault word at run time, unknown sources, shut-down, and no heap per cycle;
// the plausibility checks (an encoder jump, an out-of-range encoder, a speed beyond any joint's,
// an F/T spike and an F/T at full scale) and bus-off, each detected in the cycle of the frame
// (docs/FAULTS.md), counted, the source invalid with its last good value; receive times: gaps
// beyond the silence allowance latched (loss, late frames, a gap inside a host's backlog), a
// backlog counted, ages from the frames' receive times.
#include "firmware_if/robot_interface.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "firmware_if/bus_load.hpp"
#include "firmware_if/candump_log.hpp"
#include "firmware_if/virtual_bus.hpp"
#include "hil/sil/fault_transport.hpp"
#include "hil/sil/virtual_boards.hpp"
#include "tests/tools/alloc_counter.hpp"
#include "tests/tools/can_rig.hpp"

namespace icub::firmware_if {
namespace {

using testing::CanRig;
using testing::kPeriod;

TEST(RobotInterface, StartupBringsEveryBoardIntoTorqueControl) {
  CanRig rig;
  const int cycles = rig.start();
  ASSERT_GT(cycles, 0) << rig.host->startup_error();
  std::printf("[robot-interface] start-up of %d boards on %zu buses: %d cycles\n",
              hil::VirtualBoardSet::board_count(rig.topology), rig.topology.buses.size(), cycles);
  EXPECT_LT(cycles, 20);
  for (int j = 0; j < model::kNumJoints; ++j) {
    const hil::VirtualJointBoard& b = rig.boards->joint_board(j);
    EXPECT_EQ(b.mode(), ControlMode::kTorque) << model::kJointNames[j];
    EXPECT_TRUE(b.running()) << model::kJointNames[j];
  }
  for (std::size_t bus = 0; bus < rig.topology.buses.size(); ++bus) {
    for (std::size_t k = 0; k < rig.topology.buses[bus].boards.size(); ++k) {
      const BoardHealth& h = rig.host->health(static_cast<int>(bus), static_cast<int>(k));
      EXPECT_TRUE(h.firmware_ok) << rig.topology.buses[bus].boards[k].name;
      EXPECT_EQ(h.firmware.major, 2);
    }
    EXPECT_EQ(rig.host->counters(static_cast<int>(bus)).decode.rejected(), 0u);
    EXPECT_EQ(rig.host->counters(static_cast<int>(bus)).unknown_source, 0u);
  }
}

TEST(RobotInterface, FullCycleFramesOrderWireTimesAndValues) {
  CanRig rig;
  ASSERT_GT(rig.start(), 0) << rig.host->startup_error();
  // Run to a cycle where no periodic STATUS is due (their phases are 7 x address mod 100).
  while (rig.tick % 100 != 50) rig.cycle();
  CandumpRecorder rec(256);
  const int arm = 1;  // left_arm: four joint boards at addresses 1-4
  rig.buses[arm]->set_observer(&rec.observer("can1"));
  const std::int64_t t0 = rig.tick * 1000000;
  for (int j = 0; j < model::kNumJoints; ++j) rig.command.tau_Nm[j] = 0.1 * j - 1.0;
  rig.command.tau_Nm[3] = 50.0;  // l_shoulder_pitch: beyond its 20 N m limit
  rig.cycle();
  std::ostringstream log;
  rec.write(log);
  // Feedback in identifier order, back to back from the cycle start, then the host's setpoint
  // frame from 0.7 ms: 135 us each.
  auto at = [&](std::int64_t ns, const char* frame) {
    char prefix[64];
    std::snprintf(prefix, sizeof prefix, "(%lld.%06lld) can1 %s",
                  static_cast<long long>(kSilLogEpoch_s + (t0 + ns) / 1000000000),
                  static_cast<long long>(((t0 + ns) / 1000) % 1000000), frame);
    return std::string(prefix);
  };
  std::istringstream lines(log.str());
  std::vector<std::string> got;
  for (std::string l; std::getline(lines, l);) got.push_back(l);
  ASSERT_EQ(got.size(), 5u) << log.str();
  EXPECT_EQ(got[0].substr(0, at(135000, "110#").size()), at(135000, "110#")) << got[0];
  EXPECT_EQ(got[1].substr(0, at(270000, "120#").size()), at(270000, "120#")) << got[1];
  EXPECT_EQ(got[2].substr(0, at(405000, "130#").size()), at(405000, "130#")) << got[2];
  EXPECT_EQ(got[3].substr(0, at(540000, "140#").size()), at(540000, "140#")) << got[3];
  EXPECT_EQ(got[4].substr(0, at(835000, "10F#").size()), at(835000, "10F#")) << got[4];
  // Values through the codec: half a bit at most.
  for (int j = 0; j < model::kNumJoints; ++j) {
    EXPECT_TRUE(rig.state.joint_status[static_cast<std::size_t>(j)].valid) << model::kJointNames[j];
    EXPECT_NEAR(rig.state.joint_position_rad[j], rig.readings.joint_position_rad[j],
                0.5 * kIcubDegRad);
    EXPECT_NEAR(rig.state.joint_velocity_radps[j], rig.readings.joint_velocity_radps[j],
                0.5e-3 + 1e-12);
    EXPECT_NEAR(rig.state.joint_torque_Nm[j], rig.readings.joint_torque_Nm[j], 1e-3 + 1e-12);
  }
  for (int f = 0; f < 2; ++f) {
    const control::FtMeasurement& ft = rig.state.foot_ft[static_cast<std::size_t>(f)];
    EXPECT_TRUE(ft.status.valid);
    EXPECT_LE((ft.force_N - rig.readings.foot_ft[static_cast<std::size_t>(f)].force_N)
                  .cwiseAbs()
                  .maxCoeff(),
              1000.0 / 65536.0);
    const double torque_fs = rig.topology.buses[rig.topology.sensors[f].bus]
                                 .boards[rig.topology.sensors[f].board]
                                 .strain.torque_full_scale_Nm;
    EXPECT_LE((ft.torque_Nm - rig.readings.foot_ft[static_cast<std::size_t>(f)].torque_Nm)
                  .cwiseAbs()
                  .maxCoeff(),
              torque_fs / 65536.0);
  }
  EXPECT_TRUE(rig.state.imu.status.valid);
  EXPECT_LE(
      (rig.state.imu.orientation_xyzw - rig.readings.imu.orientation_xyzw).cwiseAbs().maxCoeff(),
      1e-4);
  EXPECT_LE((rig.state.imu.angular_velocity_radps - rig.readings.imu.angular_velocity_radps)
                .cwiseAbs()
                .maxCoeff(),
            1.1e-3);
  EXPECT_LE((rig.state.imu.linear_acceleration_mps2 - rig.readings.imu.linear_acceleration_mps2)
                .cwiseAbs()
                .maxCoeff(),
            3e-3);
  // The boards apply the setpoints (2 mN m per bit), clamped at the joint's limit.
  const model::JointVector& tau = rig.boards->torque_command(rig.readings.joint_position_rad,
                                                             rig.readings.joint_velocity_radps);
  for (int j = 0; j < model::kNumJoints; ++j) {
    const double want = std::clamp(rig.command.tau_Nm[j], -model::icub_model().torque_limit_Nm[j],
                                   model::icub_model().torque_limit_Nm[j]);
    EXPECT_NEAR(tau[j], want, 1e-3 + 1e-12) << model::kJointNames[j];
  }
  EXPECT_EQ(rig.host->saturated_joints(), 1u << 3);
}

TEST(RobotInterface, WatchdogExpiresIntoTheSafeStateAndTheHostSeesIt) {
  CanRig rig;
  ASSERT_GT(rig.start(), 0) << rig.host->startup_error();
  for (int k = 0; k < 50; ++k) rig.cycle();
  const int hip = 11;  // l_hip_pitch
  ASSERT_EQ(rig.boards->joint_board(hip).fault_word(), 0u);
  // The host stops writing: after the 20 ms watchdog the boards hold position (SetpointExpired).
  const double stop = rig.now();
  double expired = -1.0, seen = -1.0;
  for (int k = 0; k < 100 && seen < 0.0; ++k) {
    rig.cycle(CanRig::Host::kRun, false);
    if (expired < 0.0 && rig.boards->joint_board(hip).fault_word() & kJointFaultSetpointExpired)
      expired = rig.now();
    if (!rig.state.joint_status[hip].valid) seen = rig.now();
  }
  ASSERT_GT(expired, 0.0);
  EXPECT_NEAR(expired - stop, 0.021, 0.0011) << "20 ms without a setpoint, checked each cycle";
  ASSERT_GT(seen, 0.0);
  std::printf(
      "[robot-interface] watchdog: expired %.1f ms after the last setpoint, seen by the host %.1f "
      "ms later\n",
      1e3 * (expired - stop), 1e3 * (seen - expired));
  EXPECT_LE(seen - expired, 0.012 + 1e-9) << "within the fault-word bound (PROTOCOL.md section 7)";
  EXPECT_EQ(rig.boards->joint_board(hip).mode(), ControlMode::kPosition) << "the position hold";
  EXPECT_TRUE(rig.boards->joint_board(hip).running());
  EXPECT_EQ(
      rig.host->health(rig.topology.joints[hip].bus, rig.topology.joints[hip].board).fault_word,
      static_cast<std::uint32_t>(kJointFaultSetpointExpired));
}

TEST(RobotInterface, StartupWithAMissingBoardNamesIt) {
  CanRig rig;
  rig.boards->joint_board(15).set_silent(true);  // l_ankle_pitch
  EXPECT_EQ(rig.start(), -1);
  EXPECT_STREQ(rig.host->startup_error(),
               "bus 'left_knee_ankle' (can4) address 2 (joint l_ankle_pitch): no reply to "
               "GET_FIRMWARE_VERSION after 3 attempts of 20 ms");
}

TEST(RobotInterface, StartupWithAnIncompatibleProtocolNamesIt) {
  hil::VirtualBoardParams old;
  old.firmware.protocol_major = 0;
  CanRig rig(old);
  EXPECT_EQ(rig.start(), -1);
  EXPECT_NE(std::string(rig.host->startup_error())
                .find("firmware 2.1.0 speaks protocol 0.1, the host 1.1"),
            std::string::npos)
      << rig.host->startup_error();
}

TEST(RobotInterface, SilentBoardAndFaultWordAtRunTime) {
  CanRig rig;
  ASSERT_GT(rig.start(), 0) << rig.host->startup_error();
  for (int k = 0; k < 30; ++k) rig.cycle();
  const int knee = 20;  // r_knee
  rig.boards->joint_board(knee).set_silent(true);
  const double dead = rig.now();
  double silent = -1.0;
  for (int k = 0; k < 50 && silent < 0.0; ++k) {
    rig.cycle();
    if (!rig.state.joint_status[knee].valid) silent = rig.now();
  }
  ASSERT_GT(silent, 0.0);
  std::printf("[robot-interface] silent board detected after %.1f ms (bound 12 ms)\n",
              1e3 * (silent - dead));
  EXPECT_LE(silent - dead, 0.012 + 1e-9) << "the silent-board bound";
  EXPECT_GT(silent - dead, 0.010) << "not before silent_after_periods";
  EXPECT_TRUE(
      rig.host->health(rig.topology.joints[knee].bus, rig.topology.joints[knee].board).silent);
  for (int j = 0; j < model::kNumJoints; ++j) {
    if (j != knee) {
      EXPECT_TRUE(rig.state.joint_status[j].valid) << model::kJointNames[j];
    }
  }
  // OverCurrent on another board: hwFault, motor off, seen within the fault-word bound.
  const int elbow = 6;
  rig.boards->joint_board(elbow).inject_fault(kJointFaultOverCurrent);
  const double fault = rig.now();
  double seen = -1.0;
  for (int k = 0; k < 50 && seen < 0.0; ++k) {
    rig.cycle();
    if (!rig.state.joint_status[elbow].valid) seen = rig.now();
  }
  ASSERT_GT(seen, 0.0);
  std::printf("[robot-interface] OverCurrent seen after %.1f ms (bound 12 ms)\n",
              1e3 * (seen - fault));
  EXPECT_LE(seen - fault, 0.012 + 1e-9);
  EXPECT_EQ(rig.host->health(rig.topology.joints[elbow].bus, rig.topology.joints[elbow].board).mode,
            ControlMode::kHwFault);
  EXPECT_EQ(rig.boards->joint_board(elbow).torque_Nm(0, 0), 0.0);
}

TEST(RobotInterface, UnknownSourcesAndRejectedFramesAreCounted) {
  CanRig rig;
  ASSERT_GT(rig.start(), 0) << rig.host->startup_error();
  VirtualBusPort stranger(*rig.buses[0], "stranger");
  const CanFrame from9 = encode_joint_feedback(9, 0, 0, 0);
  CanFrame bad = encode_joint_feedback(1, 0, 0, 0);
  bad.dlc = 5;
  for (int k = 0; k < 10; ++k) {
    EXPECT_EQ(stranger.send({&from9, 1}), 1);
    EXPECT_EQ(stranger.send({&bad, 1}), 1);
    rig.cycle();
  }
  EXPECT_EQ(rig.host->counters(0).unknown_source, 10u);
  EXPECT_EQ(rig.host->counters(0).decode.by_status[static_cast<int>(DecodeStatus::kWrongDlc)], 10u);
  EXPECT_TRUE(rig.state.joint_status[0].valid) << "a stranger's frames change nothing";
}

TEST(RobotInterface, ShutdownHoldsPositionThenIdles) {
  CanRig rig;
  ASSERT_GT(rig.start(), 0) << rig.host->startup_error();
  for (int k = 0; k < 10; ++k) rig.cycle();
  SequenceStatus s = SequenceStatus::kPending;
  int k = 0;
  for (; k < 100 && s == SequenceStatus::kPending; ++k)
    s = rig.cycle(CanRig::Host::kShutdown, false, false);
  EXPECT_EQ(s, SequenceStatus::kPending) << "waits for the robot to be supported";
  for (int j = 0; j < model::kNumJoints; ++j) {
    EXPECT_EQ(rig.boards->joint_board(j).mode(), ControlMode::kPosition) << model::kJointNames[j];
    EXPECT_TRUE(rig.boards->joint_board(j).running())
        << "position hold, not idle, while unsupported";
  }
  const hil::VirtualJointBoard& hip = rig.boards->joint_board(11);
  const double q = rig.readings.joint_position_rad[11];
  EXPECT_DOUBLE_EQ(hip.position_reference_rad(), q) << "holds its angle";
  EXPECT_NEAR(hip.torque_Nm(q + 0.01, 0.0) - hip.torque_Nm(q, 0.0), -0.01 * hil::kPositionKp_Nmprad,
              1e-9);
  EXPECT_FALSE(hip.moving()) << "no hold posture given: no POSITION_MOVE";
  EXPECT_TRUE(rig.host->shutdown_holding());
  EXPECT_EQ(rig.host->shutdown_unheld_joints(), 0u);
  EXPECT_STREQ(rig.host->shutdown_report(), "");
  s = rig.cycle(CanRig::Host::kShutdown, false, true);
  EXPECT_EQ(s, SequenceStatus::kDone);
  rig.cycle(CanRig::Host::kNone, false);
  for (int j = 0; j < model::kNumJoints; ++j) EXPECT_FALSE(rig.boards->joint_board(j).running());
}

// One cycle as CanRig::cycle's shut-down, with a hold posture for the boards.
SequenceStatus shutdown_cycle(CanRig& rig, bool supported, const model::JointVector& hold) {
  rig.boards->send(rig.now(), rig.readings);
  for (auto& b : rig.buses) b->advance_to(rig.tick * 1000000 + testing::kReadAt_ns);
  const SequenceStatus s = rig.host->shutdown_step(rig.now(), supported, &hold, 0.2);
  ++rig.tick;
  for (auto& b : rig.buses) b->advance_to(rig.tick * 1000000);
  rig.boards->receive(rig.now());
  return s;
}

TEST(RobotInterface, ShutdownMovesEachBoardToTheHoldPostureOnceSwitched) {
  CanRig rig;
  ASSERT_GT(rig.start(), 0) << rig.host->startup_error();
  for (int k = 0; k < 10; ++k) rig.cycle();
  model::JointVector hold = rig.readings.joint_position_rad;
  hold[11] += 0.02;  // l_hip_pitch's hold posture differs from where it is
  int k = 0;
  for (; k < 10 && !rig.host->shutdown_holding(); ++k) {
    ASSERT_EQ(shutdown_cycle(rig, false, hold), SequenceStatus::kPending);
  }
  EXPECT_LE(k, 5) << "switched and read back within a few periods";
  const hil::VirtualJointBoard& hip = rig.boards->joint_board(11);
  ASSERT_EQ(hip.mode(), ControlMode::kPosition);
  EXPECT_TRUE(hip.moving()) << "toward the hold posture";
  for (int n = 0; n < 1000; ++n) rig.cycle(CanRig::Host::kNone, false);
  const double sent = kIcubDegRad * std::nearbyint(hold[11] / kIcubDegRad);  // its resolution
  EXPECT_NEAR(hip.position_reference_rad(), sent, 1e-12);
  EXPECT_EQ(rig.host->shutdown_unheld_joints(), 0u);
}

TEST(RobotInterface, ShutdownGivesUpASilentBoardAndTheOthersHold) {
  CanRig rig;
  ASSERT_GT(rig.start(), 0) << rig.host->startup_error();
  for (int k = 0; k < 10; ++k) rig.cycle();
  const int knee = 20;  // r_knee
  rig.boards->joint_board(knee).set_silent(true);
  const model::JointVector hold = rig.readings.joint_position_rad;
  int k = 0;
  for (; k < 200 && !rig.host->shutdown_holding(); ++k) {
    ASSERT_EQ(shutdown_cycle(rig, false, hold), SequenceStatus::kPending) << "never failed";
  }
  EXPECT_NEAR(k, 3 * 20, 2) << "3 attempts of 20 ms, then given up";
  EXPECT_EQ(rig.host->shutdown_unheld_joints(), 1u << knee);
  const std::string report = rig.host->shutdown_report();
  EXPECT_NE(report.find("r_knee"), std::string::npos) << report;
  EXPECT_NE(report.find("1 joint board(s) not holding"), std::string::npos) << report;
  for (int j = 0; j < model::kNumJoints; ++j) {
    if (j == knee) continue;
    EXPECT_EQ(rig.boards->joint_board(j).mode(), ControlMode::kPosition) << model::kJointNames[j];
  }
  EXPECT_EQ(shutdown_cycle(rig, true, hold), SequenceStatus::kDone) << "idle once supported";
  rig.cycle(CanRig::Host::kNone, false);
  for (int j = 0; j < model::kNumJoints; ++j) {
    if (j == knee) continue;
    EXPECT_FALSE(rig.boards->joint_board(j).running()) << model::kJointNames[j];
  }
}

TEST(RobotInterface, BusyTimeOverARunMatchesTheBudget) {
  // A second of steady cycles: the setpoints, the 1 kHz feedback and sensor frames and the 10 Hz
  // STATUS are the budget's periodic part (no fault: no STATUS on change; no polling).
  CanRig rig;
  ASSERT_GT(rig.start(), 0) << rig.host->startup_error();
  for (int k = 0; k < 100; ++k) rig.cycle();
  std::vector<std::int64_t> busy0;
  for (const auto& b : rig.buses) busy0.push_back(b->busy_ns());
  for (int k = 0; k < 1000; ++k) rig.cycle();
  const std::vector<BusLoad> loads = bus_loads(rig.topology);
  for (std::size_t b = 0; b < rig.buses.size(); ++b) {
    const double measured =
        static_cast<double>(rig.buses[b]->busy_ns() - busy0[b]) * 1e-9;  // s in 1 s
    const double budget = loads[b].periodic_bps / loads[b].bitrate_bps;
    std::printf("[robot-interface] %-17s busy %.4f s of 1 s, periodic budget %.4f\n",
                loads[b].bus.c_str(), measured, budget);
    EXPECT_NEAR(measured, budget, 0.01 * budget) << loads[b].bus;
    EXPECT_LE(measured, loads[b].load()) << "never above the worst case";
  }
}

// The cycle of the first read that shows the joint invalid, from the cycle the fault starts in
// (its frames go out at that cycle's start, the host reads 0.7 ms later): 0 = the same cycle.
template <class Invalid>
int cycles_to_detect(CanRig& rig, Invalid invalid, int max_cycles = 50) {
  for (int k = 0; k < max_cycles; ++k) {
    rig.cycle();
    if (invalid()) return k;
  }
  return -1;
}

TEST(RobotInterface, EncoderJumpIsDroppedInItsCycleCountedAndTheLastGoodValueKept) {
  CanRig rig;
  ASSERT_GT(rig.start(), 0) << rig.host->startup_error();
  for (int k = 0; k < 20; ++k) rig.cycle();
  const int hip = model::joint_index("l_hip_pitch");
  const JointSlot slot = rig.topology.joints[hip];
  const double good = rig.state.joint_position_rad[hip];
  // 0.1 rad in one 1 ms frame: 100 rad/s, five times the 20 rad/s bound. Three frames.
  rig.boards->joint_board(hip).inject_position_offset(0.1);
  const int detected = cycles_to_detect(rig, [&] { return !rig.state.joint_status[hip].valid; });
  EXPECT_EQ(detected, 0) << "the frame of the jump's cycle is dropped";
  for (int k = 0; k < 2; ++k) {
    EXPECT_FALSE(rig.state.joint_status[hip].valid);
    EXPECT_EQ(rig.state.joint_position_rad[hip], good) << "the last good value";
    EXPECT_GT(rig.state.joint_status[hip].age_s, 0.0) << "its age grows";
    EXPECT_TRUE(rig.host->health(slot.bus, slot.board).implausible);
    EXPECT_FALSE(rig.host->health(slot.bus, slot.board).silent) << "the board still talks";
    rig.cycle();
  }
  EXPECT_EQ(rig.host->counters(slot.bus).encoder_jump, 3u);
  for (int j = 0; j < model::kNumJoints; ++j) {
    if (j != hip) {
      EXPECT_TRUE(rig.state.joint_status[j].valid) << model::kJointNames[j];
    }
  }
  // The glitch ends: the next frame is good again.
  rig.boards->joint_board(hip).inject_position_offset(0.0);
  rig.cycle();
  EXPECT_TRUE(rig.state.joint_status[hip].valid);
  // Received in this cycle: its age is its wait for the read (at most the read's 0.7 ms).
  EXPECT_GT(rig.state.joint_status[hip].age_s, 0.0);
  EXPECT_LT(rig.state.joint_status[hip].age_s, 1e-9 * testing::kReadAt_ns);
  EXPECT_EQ(rig.host->counters(slot.bus).encoder_jump, 3u);
  std::printf(
      "[robot-interface] encoder jump of 0.1 rad in 1 ms: dropped in the cycle of its frame\n");
}

TEST(RobotInterface, APersistentEncoderOffsetIsTakenOnlyOnceItLooksLikeMotion) {
  // The checks bound the speed since the last good frame and its mismatch with the reported
  // speed, so a lasting offset d reads as motion and is accepted d / min(max_joint_speed_radps,
  // max_velocity_mismatch_radps) later (docs/FAULTS.md): 60 ms for 0.3 rad, past the
  // controller's 20-tick ride-through.
  CanRig rig;
  ASSERT_GT(rig.start(), 0) << rig.host->startup_error();
  for (int k = 0; k < 20; ++k) rig.cycle();
  const int knee = model::joint_index("r_knee");
  const double d = 0.3;
  rig.boards->joint_board(knee).inject_position_offset(d);
  int invalid = 0;
  for (int k = 0; k < 200 && (invalid == 0 || !rig.state.joint_status[knee].valid); ++k) {
    rig.cycle();
    if (!rig.state.joint_status[knee].valid) ++invalid;
  }
  // The position change d over the elapsed time must come within the mismatch of the reported
  // speed (the rig's joint reports a constant speed, its position does not move).
  const double reported = rig.readings.joint_velocity_radps[knee];
  const double v = std::min(rig.host->plausibility().max_joint_speed_radps,
                            rig.host->plausibility().max_velocity_mismatch_radps + reported);
  EXPECT_EQ(invalid, static_cast<int>(std::ceil(d / v / testing::kPeriod - 1e-9)) - 1);
  EXPECT_TRUE(rig.state.joint_status[knee].valid);
  EXPECT_NEAR(rig.state.joint_position_rad[knee], rig.readings.joint_position_rad[knee] + d,
              kIcubDegRad);
}

TEST(RobotInterface, OutOfRangeEncoderStaysInvalidWhileItLasts) {
  CanRig rig;
  ASSERT_GT(rig.start(), 0) << rig.host->startup_error();
  for (int k = 0; k < 20; ++k) rig.cycle();
  const int ankle = model::joint_index("l_ankle_roll");
  const JointSlot slot = rig.topology.joints[ankle];
  const double good = rig.state.joint_position_rad[ankle];
  const double margin = rig.host->plausibility().joint_limit_margin_rad;
  // Just beyond the limit plus the margin: a change small enough for the speed check.
  const double bad = model::icub_model().q_upper_rad[ankle] + margin + 0.002;
  rig.boards->joint_board(ankle).inject_position_value(bad);
  rig.readings.joint_position_rad[ankle] = bad - 0.005;  // the true joint next to it
  rig.cycle();
  EXPECT_FALSE(rig.state.joint_status[ankle].valid) << "in the cycle of the frame";
  for (int k = 0; k < 100; ++k) {
    rig.cycle();
    ASSERT_FALSE(rig.state.joint_status[ankle].valid) << "cycle " << k;
    EXPECT_EQ(rig.state.joint_position_rad[ankle], good);
  }
  EXPECT_EQ(rig.host->counters(slot.bus).encoder_out_of_range, 101u);
  EXPECT_EQ(rig.host->counters(slot.bus).encoder_jump, 0u);
  // From the last good frame's receive time, 101 cycles and its wait for the read ago.
  EXPECT_GE(rig.state.joint_status[ankle].age_s, 0.101);
  EXPECT_LT(rig.state.joint_status[ankle].age_s, 0.101 + 1e-9 * testing::kReadAt_ns);
  EXPECT_FALSE(rig.host->health(slot.bus, slot.board).silent);
  // Back in range: valid at once (the true joint moved 5 mm from the bad reading, not from the
  // last good one: the speed check bounds the change since that one, 101 ms ago).
  rig.boards->joint_board(ankle).inject_position_value(std::nan(""));
  rig.cycle();
  EXPECT_TRUE(rig.state.joint_status[ankle].valid);
  EXPECT_NEAR(rig.state.joint_position_rad[ankle], bad - 0.005, kIcubDegRad);
}

TEST(RobotInterface, ASpeedBeyondAnyJointsIsDropped) {
  CanRig rig;
  ASSERT_GT(rig.start(), 0) << rig.host->startup_error();
  for (int k = 0; k < 20; ++k) rig.cycle();
  const int elbow = model::joint_index("r_elbow");
  const JointSlot slot = rig.topology.joints[elbow];
  const double good_velocity = rig.state.joint_velocity_radps[elbow];
  rig.readings.joint_velocity_radps[elbow] = 25.0;
  rig.cycle();
  EXPECT_FALSE(rig.state.joint_status[elbow].valid);
  EXPECT_EQ(rig.state.joint_velocity_radps[elbow], good_velocity);
  EXPECT_EQ(rig.host->counters(slot.bus).encoder_jump, 1u);
  // 19 rad/s with the position moving at that speed: taken.
  rig.readings.joint_velocity_radps[elbow] = 19.0;
  rig.readings.joint_position_rad[elbow] += 19.0 * 2 * testing::kPeriod;  // since the last good
  rig.cycle();
  EXPECT_TRUE(rig.state.joint_status[elbow].valid);
}

TEST(RobotInterface, ASpeedThePositionDoesNotShowIsDropped) {
  // A flipped high bit of the velocity word: 8.2 rad/s reported, the position still.
  CanRig rig;
  ASSERT_GT(rig.start(), 0) << rig.host->startup_error();
  for (int k = 0; k < 20; ++k) rig.cycle();
  const int elbow = model::joint_index("r_elbow");
  const JointSlot slot = rig.topology.joints[elbow];
  const double good_velocity = rig.state.joint_velocity_radps[elbow];
  rig.readings.joint_velocity_radps[elbow] = good_velocity + 8.192;
  rig.cycle();
  EXPECT_FALSE(rig.state.joint_status[elbow].valid);
  EXPECT_EQ(rig.state.joint_velocity_radps[elbow], good_velocity);
  EXPECT_EQ(rig.host->counters(slot.bus).encoder_jump, 1u);
  rig.readings.joint_velocity_radps[elbow] = good_velocity;
  rig.cycle();
  EXPECT_TRUE(rig.state.joint_status[elbow].valid);
}

TEST(RobotInterface, FtSpikeInvalidatesThatFrameOnly) {
  CanRig rig;
  ASSERT_GT(rig.start(), 0) << rig.host->startup_error();
  for (int k = 0; k < 20; ++k) rig.cycle();
  const int left = 0;
  const SensorSlot slot = rig.topology.sensors[left];
  const model::Vec3 good = rig.state.foot_ft[left].force_N;
  // 700 N on z in one frame (the bound is 600 N per frame interval; 860 N is in range).
  rig.boards->strain_board(model::Foot::kLeft)
      .inject_ft_spike(model::Vec3(0.0, 0.0, 700.0), model::Vec3::Zero(), 1);
  rig.cycle();
  EXPECT_FALSE(rig.state.foot_ft[left].status.valid) << "in the cycle of the frame";
  EXPECT_EQ(rig.state.foot_ft[left].force_N, good) << "the last good value";
  EXPECT_TRUE(rig.state.foot_ft[1].status.valid);
  EXPECT_EQ(rig.host->counters(slot.bus).ft_spike, 1u);
  rig.cycle();
  EXPECT_TRUE(rig.state.foot_ft[left].status.valid) << "the next frame is good";
  // A torque of 35 N m (a 34.7 N m change: within the step), then -70 N m on it for one frame
  // (-35 N m, a change of 70 N m beyond the 60 N m step): dropped.
  rig.readings.foot_ft[left].torque_Nm.x() = 35.0;
  rig.cycle();
  EXPECT_TRUE(rig.state.foot_ft[left].status.valid);
  rig.boards->strain_board(model::Foot::kLeft)
      .inject_ft_spike(model::Vec3::Zero(), model::Vec3(-70.0, 0.0, 0.0), 1);
  rig.cycle();
  EXPECT_FALSE(rig.state.foot_ft[left].status.valid);
  EXPECT_NEAR(rig.state.foot_ft[left].torque_Nm.x(), 35.0, 0.01);
  EXPECT_EQ(rig.host->counters(slot.bus).ft_spike, 2u);
  rig.cycle();
  EXPECT_TRUE(rig.state.foot_ft[left].status.valid);
  // 990 N (of the 1000 N full scale) reached in steps of 150 N per frame: in range, valid; then
  // 1200 N, read at the full scale: dropped.
  while (rig.readings.foot_ft[left].force_N.z() < 990.0) {
    rig.readings.foot_ft[left].force_N.z() =
        std::min(990.0, rig.readings.foot_ft[left].force_N.z() + 150.0);
    rig.cycle();
    ASSERT_TRUE(rig.state.foot_ft[left].status.valid) << rig.readings.foot_ft[left].force_N.z();
  }
  rig.readings.foot_ft[left].force_N.z() = 1200.0;
  rig.cycle();
  EXPECT_FALSE(rig.state.foot_ft[left].status.valid) << "at full scale";
  EXPECT_NEAR(rig.state.foot_ft[left].force_N.z(), 990.0, 0.05);
  EXPECT_EQ(rig.host->counters(slot.bus).ft_spike, 3u);
  // After 8 frames lost the step allowed is 10 frame intervals' (6000 N): a change of 1090 N,
  // which one frame later would be a spike, is taken.
  rig.boards->strain_board(model::Foot::kLeft).set_silent(true);
  for (int k = 0; k < 8; ++k) rig.cycle();
  rig.readings.foot_ft[left].force_N.z() = -100.0;
  rig.boards->strain_board(model::Foot::kLeft).set_silent(false);
  rig.cycle();
  EXPECT_TRUE(rig.state.foot_ft[left].status.valid) << "1090 N after 10 frame intervals";
  EXPECT_NEAR(rig.state.foot_ft[left].force_N.z(), -100.0, 0.05);
}

TEST(RobotInterface, BusOffInvalidatesItsJointsAtTheNextRead) {
  CanRig rig;
  ASSERT_GT(rig.start(), 0) << rig.host->startup_error();
  for (int k = 0; k < 20; ++k) rig.cycle();
  const int bus = rig.topology.joints[model::joint_index("r_hip_pitch")].bus;
  auto* host_port = static_cast<VirtualBusPort*>(rig.host_ports[static_cast<std::size_t>(bus)]);
  rig.buses[static_cast<std::size_t>(bus)]->set_bus_off(host_port->node(), true);
  rig.cycle();
  EXPECT_TRUE(rig.host->counters(bus).bus_off);
  for (int j = 0; j < model::kNumJoints; ++j) {
    EXPECT_EQ(rig.state.joint_status[j].valid, rig.topology.joints[j].bus != bus)
        << model::kJointNames[j];
  }
  rig.buses[static_cast<std::size_t>(bus)]->set_bus_off(host_port->node(), false);
  rig.cycle();
  EXPECT_FALSE(rig.host->counters(bus).bus_off);
  EXPECT_EQ(rig.host->counters(bus).bus_off_reads, 1u);
  for (int j = 0; j < model::kNumJoints; ++j) EXPECT_TRUE(rig.state.joint_status[j].valid);
}

TEST(RobotInterface, PlausibilityConfigErrorsNameTheField) {
  testing::CanRig rig;
  auto message = [&](PlausibilityConfig p) {
    try {
      RobotInterface host(rig.topology, rig.host_ports, {}, p);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  PlausibilityConfig p;
  p.max_joint_speed_radps = 0.0;
  EXPECT_EQ(message(p),
            "RobotInterface: PlausibilityConfig.max_joint_speed_radps: expected > 0 (rad/s)");
  p = {};
  p.joint_limit_margin_rad = -0.1;
  EXPECT_EQ(message(p),
            "RobotInterface: PlausibilityConfig.joint_limit_margin_rad: expected >= 0 (rad)");
  p = {};
  p.ft_max_force_step_N = std::nan("");
  EXPECT_EQ(message(p), "RobotInterface: PlausibilityConfig.ft_max_force_step_N: expected > 0 (N)");
  p = {};
  p.ft_full_scale_fraction = 1.5;
  EXPECT_EQ(message(p),
            "RobotInterface: PlausibilityConfig.ft_full_scale_fraction: expected in (0, 1]");
}

// The crane start-up's interface: boards started in position mode, moved with POSITION_MOVE,
// switched to torque from the setpoints they hold; F/T offsets subtracted from the readings.
TEST(RobotInterface, PositionStartUpMoveAndSwitchToTorque) {
  StartupConfig startup;
  startup.joint_mode = firmware_if::ControlMode::kPosition;
  startup.min_protocol_minor = 1;
  CanRig rig({}, startup);
  ASSERT_GT(rig.start(), 0) << rig.host->startup_error();
  for (int j = 0; j < model::kNumJoints; ++j) {
    EXPECT_EQ(rig.boards->joint_board(j).mode(), firmware_if::ControlMode::kPosition) << j;
  }
  // Every board's reference moves toward its target (0.1 rad above where it stands).
  model::JointVector target = rig.readings.joint_position_rad;
  target.array() += 0.1;
  rig.host->move_to(target, 0.5);
  for (int k = 0; k < 60; ++k) rig.cycle(CanRig::Host::kRun, false);
  for (int j = 0; j < model::kNumJoints; ++j) {
    const double ref = rig.boards->joint_board(j).position_reference_rad();
    EXPECT_GT(ref, rig.readings.joint_position_rad[j] + 1e-4) << j;
    EXPECT_LT(ref, target[j] + 1e-9) << j;
  }
  // The first setpoints a period before the switch; then SET_CONTROL_MODE torque, read back.
  rig.command.tau_Nm = model::JointVector::Constant(1.5);
  rig.cycle(CanRig::Host::kRun, true);
  int periods = 0;
  SequenceStatus s = SequenceStatus::kPending;
  while (s == SequenceStatus::kPending && periods < 100) {
    const double t = rig.now();
    s = rig.host->torque_switch_step(t);
    rig.cycle(CanRig::Host::kRun, true);
    ++periods;
  }
  EXPECT_EQ(s, SequenceStatus::kDone) << rig.host->startup_error();
  for (int j = 0; j < model::kNumJoints; ++j) {
    const hil::VirtualJointBoard& b = rig.boards->joint_board(j);
    EXPECT_EQ(b.mode(), firmware_if::ControlMode::kTorque) << j;
    EXPECT_NEAR(b.setpoint_Nm(), 1.5, 0.002) << j;  // one 2 mN m bit
  }
  // Offsets: subtracted from the next readings, per foot and axis.
  std::array<firmware_if::FtOffset, 2> offsets{};
  offsets[0].force_N = {1.0, -2.0, 10.0};
  offsets[1].torque_Nm = {0.1, 0.2, -0.3};
  rig.host->set_ft_offsets(offsets);
  rig.cycle(CanRig::Host::kRun, true);
  rig.cycle(CanRig::Host::kRun, true);
  for (std::size_t f = 0; f < 2; ++f) {
    const control::FtMeasurement& ft = rig.state.foot_ft[f];
    for (int k = 0; k < 3; ++k) {
      const auto i = static_cast<std::size_t>(k);
      EXPECT_NEAR(ft.force_N[k], rig.readings.foot_ft[f].force_N[k] - offsets[f].force_N[i], 0.05)
          << f << ' ' << k;
      EXPECT_NEAR(ft.torque_Nm[k], rig.readings.foot_ft[f].torque_Nm[k] - offsets[f].torque_Nm[i],
                  0.005)
          << f << ' ' << k;
    }
  }
}

TEST(RobotInterface, APositionStartUpNeedsProtocol11AndAValidMode) {
  StartupConfig startup;
  startup.joint_mode = firmware_if::ControlMode::kPosition;
  startup.min_protocol_minor = 1;
  hil::VirtualBoardParams old_boards;
  old_boards.firmware.protocol_minor = 0;
  CanRig rig(old_boards, startup);
  EXPECT_EQ(rig.start(), -1);
  EXPECT_NE(
      std::string(rig.host->startup_error()).find("speaks protocol 1.0, the start-up needs 1.1"),
      std::string::npos)
      << rig.host->startup_error();
  StartupConfig velocity;
  velocity.joint_mode = firmware_if::ControlMode::kVelocity;
  try {
    CanRig bad({}, velocity);
    FAIL() << "a velocity-mode start-up was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(
        std::string(e.what()).find("startup.interface.joint_mode: expected torque or position"),
        std::string::npos)
        << e.what();
  }
}

// A rig whose host reads through a decorator T on every bus (built before the start-up).
template <class T>
struct WrappedRig {
  CanRig rig;
  std::vector<std::unique_ptr<T>> ports;
  WrappedRig() {
    std::vector<CanTransport*> raw;
    for (CanTransport* p : rig.host_ports) {
      ports.push_back(std::make_unique<T>(*p));
      raw.push_back(ports.back().get());
    }
    rig.host = std::make_unique<RobotInterface>(rig.topology, raw);
  }
  T& port(int bus) { return *ports[static_cast<std::size_t>(bus)]; }
};

// Frames whose receive times lie age_ns before they did (a host that took that long to read).
class OldFrames final : public CanTransport {
 public:
  explicit OldFrames(CanTransport& inner) : inner_(&inner) {}
  [[nodiscard]] int send(std::span<const CanFrame> frames) noexcept override {
    return inner_->send(frames);
  }
  int receive(std::span<CanFrame> out) noexcept override {
    const int n = inner_->receive(out);
    for (int k = 0; k < n; ++k) out[static_cast<std::size_t>(k)].timestamp_ns -= age_ns;
    return n;
  }
  TransportStatus status() const noexcept override { return inner_->status(); }
  std::int64_t receive_clock_ns() const noexcept override { return inner_->receive_clock_ns(); }
  std::int64_t age_ns = 0;

 private:
  CanTransport* inner_;
};

const BoardHealth& joint_health(const CanRig& rig, int j) {
  const JointSlot& slot = rig.topology.joints[static_cast<std::size_t>(j)];
  return rig.host->health(slot.bus, slot.board);
}

// S = silent_after_periods lost frames in a row ride through (a gap of S + 1 intervals); one
// more is silence, latched: the frames that follow do not make the joint valid again.
TEST(RobotInterface, AGapBeyondTheAllowanceLatchesSilence) {
  CanRig rig;
  ASSERT_GT(rig.start(), 0) << rig.host->startup_error();
  for (int k = 0; k < 30; ++k) rig.cycle();
  const int S = rig.topology.silent_after_periods;
  const int hip = model::joint_index("l_hip_pitch"), knee = model::joint_index("r_knee");
  rig.boards->joint_board(hip).set_silent(true);
  for (int k = 0; k < S; ++k) {
    rig.cycle();
    EXPECT_TRUE(rig.state.joint_status[hip].valid) << k;
  }
  rig.boards->joint_board(hip).set_silent(false);
  for (int k = 0; k < 50; ++k) {
    rig.cycle();
    ASSERT_TRUE(rig.state.joint_status[hip].valid) << k;
  }
  EXPECT_FALSE(joint_health(rig, hip).silent);
  rig.boards->joint_board(knee).set_silent(true);
  for (int k = 0; k < S + 1; ++k) rig.cycle();
  rig.boards->joint_board(knee).set_silent(false);
  for (int k = 0; k < 200; ++k) {
    rig.cycle();
    ASSERT_FALSE(rig.state.joint_status[knee].valid) << "latched, cycle " << k;
  }
  const BoardHealth& h = joint_health(rig, knee);
  EXPECT_TRUE(h.silent);
  EXPECT_GT(h.silent_gap_s, (S + 1.5) * kPeriod)
      << "beyond S periods, an interval and half a period";
  EXPECT_LT(h.silent_gap_s, (S + 2.5) * kPeriod);
  EXPECT_GT(h.last_frame_s, rig.now() - 2 * kPeriod) << "it talks again";
  EXPECT_EQ(rig.host->counters(rig.topology.joints[knee].bus).silences, 1u);
  for (int j = 0; j < model::kNumJoints; ++j) {
    if (j != knee) {
      EXPECT_TRUE(rig.state.joint_status[j].valid) << model::kJointNames[j];
    }
  }
}

// Frames d cycles late from some cycle on: d <= S rides through with d cycles of extra
// latency; d > S is a gap of d + 1 intervals at the onset: silent, detected within the
// silent-board bound and latched, though a frame arrives every period after it.
TEST(RobotInterface, LateFramesBeyondTheAllowanceAreASilentBoard) {
  WrappedRig<hil::FaultInjectingTransport> w;
  CanRig& rig = w.rig;
  ASSERT_GT(rig.start(), 0) << rig.host->startup_error();
  for (int k = 0; k < 30; ++k) rig.cycle();
  const int S = rig.topology.silent_after_periods;
  const int hip = model::joint_index("l_hip_pitch"), knee = model::joint_index("r_knee");
  const int on_time = rig.topology.joints[hip].bus, late = rig.topology.joints[knee].bus;
  hil::FrameFaults f;
  f.delay_cycles = S;
  w.port(on_time).set_receive_faults(f);
  f.delay_cycles = S + 1;
  w.port(late).set_receive_faults(f);
  const double onset = rig.now();
  double detected = -1.0;
  for (int k = 0; k < 200; ++k) {
    rig.cycle();
    ASSERT_TRUE(rig.state.joint_status[hip].valid) << "d = S, cycle " << k;
    if (detected < 0.0 && !rig.state.joint_status[knee].valid) detected = rig.now() - kPeriod;
    if (detected >= 0.0) {
      ASSERT_FALSE(rig.state.joint_status[knee].valid) << "cycle " << k;
    }
  }
  ASSERT_GE(detected, 0.0);
  std::printf("[robot-interface] frames %d cycles late: silent %.1f ms after the onset\n", S + 1,
              1e3 * (detected - onset));
  EXPECT_LE(detected - onset, 0.012 + 1e-9) << "the silent-board bound";
  EXPECT_TRUE(joint_health(rig, knee).silent);
  EXPECT_FALSE(joint_health(rig, hip).silent);
  EXPECT_EQ(rig.host->counters(late).silences, rig.topology.buses[late].boards.size());
  EXPECT_EQ(rig.host->counters(late).backlog_frames, 0u) << "late on the way, not in a queue";
}

// The host does not read for a while (a stalled process): its frames wait in the queues. What
// waited beyond backlog_after_periods is counted; the sources are valid, their ages from the
// newest frames' receive times; a board's gap inside the backlog is still silence.
TEST(RobotInterface, AHostStallIsABacklogAndAGapInsideItIsStillSeen) {
  CanRig rig;
  ASSERT_GT(rig.start(), 0) << rig.host->startup_error();
  for (int k = 0; k < 30; ++k) rig.cycle();
  for (int b = 0; b < static_cast<int>(rig.topology.buses.size()); ++b) {
    EXPECT_EQ(rig.host->counters(b).backlog_frames, 0u) << "none in steady cycles";
  }
  for (int k = 0; k < 15; ++k) rig.cycle(CanRig::Host::kNone);  // the setpoints still go out
  rig.cycle();
  for (int b = 0; b < static_cast<int>(rig.topology.buses.size()); ++b) {
    EXPECT_GT(rig.host->counters(b).backlog_frames, 0u) << rig.topology.buses[b].name;
  }
  for (int j = 0; j < model::kNumJoints; ++j) {
    EXPECT_TRUE(rig.state.joint_status[j].valid) << model::kJointNames[j];
    EXPECT_LT(rig.state.joint_status[j].age_s, kPeriod) << model::kJointNames[j];
  }
  EXPECT_TRUE(rig.state.imu.status.valid);
  // Stalled for 30 cycles, in which the r_knee board is silent for 15: its newest frame is
  // fresh when the host reads again, but the gap between two of its frames is 16 intervals.
  const int knee = model::joint_index("r_knee");
  for (int k = 0; k < 30; ++k) {
    rig.boards->joint_board(knee).set_silent(k >= 5 && k < 20);
    rig.cycle(CanRig::Host::kNone);
  }
  rig.cycle();
  EXPECT_FALSE(rig.state.joint_status[knee].valid);
  EXPECT_TRUE(joint_health(rig, knee).silent);
  EXPECT_NEAR(joint_health(rig, knee).silent_gap_s, 16 * kPeriod, 0.5 * kPeriod);
  for (int j = 0; j < model::kNumJoints; ++j) {
    if (j != knee) {
      EXPECT_TRUE(rig.state.joint_status[j].valid) << model::kJointNames[j];
    }
  }
}

// Frames that were received long before their read (old receive times from the transport):
// counted, their age runs from their receive time, and beyond the allowance they are silence
// however regularly they come.
TEST(RobotInterface, OldReceiveTimesAgeTheSource) {
  WrappedRig<OldFrames> w;
  CanRig& rig = w.rig;
  const int hip = model::joint_index("l_hip_pitch"), knee = model::joint_index("r_knee");
  const int hip_bus = rig.topology.joints[hip].bus, knee_bus = rig.topology.joints[knee].bus;
  w.port(hip_bus).age_ns = 5000000;
  w.port(knee_bus).age_ns = 13000000;
  ASSERT_GT(rig.start(), 0) << rig.host->startup_error();
  const std::uint64_t before = rig.host->counters(hip_bus).backlog_frames;
  for (int k = 0; k < 20; ++k) {
    rig.cycle();
    ASSERT_TRUE(rig.state.joint_status[hip].valid);
    ASSERT_GE(rig.state.joint_status[hip].age_s, 0.005);
    ASSERT_LT(rig.state.joint_status[hip].age_s, 0.005 + 1e-9 * testing::kReadAt_ns);
    ASSERT_FALSE(rig.state.joint_status[knee].valid) << "13 ms old: beyond the allowance";
  }
  EXPECT_GE(rig.host->counters(hip_bus).backlog_frames - before,
            20 * rig.topology.buses[hip_bus].boards.size())
      << "every feedback frame at least";
  EXPECT_FALSE(joint_health(rig, hip).silent);
  EXPECT_TRUE(joint_health(rig, knee).silent);
  EXPECT_GT(joint_health(rig, knee).silent_gap_s, 0.013);
  for (int j = 0; j < model::kNumJoints; ++j) {
    const int bus = rig.topology.joints[j].bus;
    if (bus != knee_bus) {
      EXPECT_TRUE(rig.state.joint_status[j].valid) << model::kJointNames[j];
    }
    if (bus != knee_bus && bus != hip_bus) {
      EXPECT_LT(rig.state.joint_status[j].age_s, kPeriod) << model::kJointNames[j];
    }
  }
}

TEST(RobotInterface, NoHeapPerCycle) {
  CanRig rig;
  ASSERT_GT(rig.start(), 0) << rig.host->startup_error();
  for (int k = 0; k < 10; ++k) rig.cycle();
  std::size_t n = 0;
  {
    const testing::AllocationGuard guard;
    for (int k = 0; k < 2000; ++k) {
      rig.command.tau_Nm.setConstant(0.001 * k);
      rig.cycle();
    }
    n = guard.count();
  }
  for (int j = 0; j < model::kNumJoints; ++j) EXPECT_TRUE(rig.state.joint_status[j].valid);
  if (!testing::kAllocationCountingAvailable) {
    GTEST_SKIP() << "no malloc counting under ASan";
  }
  EXPECT_EQ(n, 0u) << "read, write, the boards and the buses over 2000 cycles";
}

}  // namespace
}  // namespace icub::firmware_if
