// The benchmarks' own command-line flag, shared by model_bench, sim_bench, control_bench and
// ik_bench.
#pragma once

#include <cstdlib>
#include <cstring>

namespace icub::bench {

// Removes --icub_iterations=N from argv (Google Benchmark rejects unknown flags) and stores N in
// iterations (left unchanged when the flag is absent). False when N is not a positive integer.
inline bool strip_iterations_flag(int& argc, char** argv, long& iterations) {
  constexpr const char* kFlag = "--icub_iterations=";
  int out = 1;
  for (int k = 1; k < argc; ++k) {
    if (std::strncmp(argv[k], kFlag, std::strlen(kFlag)) == 0) {
      char* end = nullptr;
      iterations = std::strtol(argv[k] + std::strlen(kFlag), &end, 10);
      if (end == nullptr || *end != '\0' || iterations <= 0) return false;
    } else {
      argv[out++] = argv[k];
    }
  }
  argc = out;
  argv[argc] = nullptr;
  return true;
}

}  // namespace icub::bench
