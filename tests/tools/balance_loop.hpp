// Forwarding header: the in-process closed loop lives in hil/sil/inprocess_loop.hpp (used by
// `icub-sil balance` too); the controller's tests and benchmarks keep their names.
#pragma once

#include "hil/sil/inprocess_loop.hpp"
#include "tests/tools/sim_sensor_state.hpp"

namespace icub::testing {
using BalanceLoop = hil::InProcessLoop;
using BalanceLoopConfig = hil::InProcessLoopConfig;
}  // namespace icub::testing
