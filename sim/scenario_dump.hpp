// The effective scenario as YAML, in the scenario file's layout (sim/scenario.hpp) with every key
// present (but the base pose of a standing start) and numbers printed so that they read back as
// the same double (angles are stored in rad and printed in deg, within rounding); reading the text
// back gives the same scenario. For `--print-config`: what a run would use, after defaults and
// command-line overrides. Configure time: allocates.
#pragma once

#include <string>

#include "sim/scenario.hpp"

namespace icub::sim {

// description, duration_s, sim, initial, posture_hold, pushes, sensors, mismatch, fall.
std::string scenario_yaml(const Scenario& s);

// The sections of a scenario that a push experiment uses: sim, sensors, mismatch, fall.
std::string plant_sections_yaml(const Scenario& s);

}  // namespace icub::sim
