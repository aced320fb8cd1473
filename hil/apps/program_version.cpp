// Its own file so that a new git description recompiles this alone, not the programs.
#include "hil/apps/program_version.hpp"

#include "icub_version.hpp"

namespace icub::hil {

std::string program_version(std::string_view program) {
  std::string s(program);
  s += ' ';
  s += kVersion;
  if (kGitDescribe[0] != '\0') {
    s += " (";
    s += kGitDescribe;
    s += ')';
  }
  return s;
}

}  // namespace icub::hil
