// The programs' --version line: "<program> <version>" and, from a git checkout, " (<git
// describe>)" (icub_version.hpp, generated at configure time). Never written to a run's outputs.
#pragma once

#include <string>
#include <string_view>

namespace icub::hil {

std::string program_version(std::string_view program);

}  // namespace icub::hil
