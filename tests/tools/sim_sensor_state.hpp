// Forwarding header: the converter lives in hil/sil/sim_sensor_state.hpp.
#pragma once

#include "hil/sil/sim_sensor_state.hpp"

namespace icub::testing {
using hil::to_sensor_state;
}  // namespace icub::testing
