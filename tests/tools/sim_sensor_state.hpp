// Forwarding header: the converter lives in hil/sim_sensor_state.hpp.
#pragma once

#include "hil/sim_sensor_state.hpp"

namespace icub::testing {
using hil::to_sensor_state;
}  // namespace icub::testing
