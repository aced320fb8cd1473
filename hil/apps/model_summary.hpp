// Human-readable summary of the compiled-in model: joints, mass, CoM height, frames.
#pragma once

#include <iosfwd>

namespace icub::hil {

// Prints the summary; returns 0.
[[nodiscard]] int print_model_summary(std::ostream& out);

}  // namespace icub::hil
