// The timing budget as a benchmark (bench-timing, bench.timing_smoke):
// hil/experiments/timing_command.hpp with the options of `icub-sil timing`
// (hil/experiments/timing_options.hpp).
#include <iostream>

#include <CLI/CLI.hpp>

#include "hil/experiments/timing_command.hpp"
#include "hil/experiments/timing_options.hpp"

int main(int argc, char** argv) {
  CLI::App app{"The timing budget of the host period in SIL mode 1 (as `icub-sil timing`)"};
  icub::hil::TimingOptions options;
  icub::hil::add_timing_options(app, options);
  CLI11_PARSE(app, argc, argv);
  return icub::hil::timing_command(options, std::cout, std::cerr);
}
