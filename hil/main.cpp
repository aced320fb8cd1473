// icub-sil: the project's main executable. Today it prints the model summary; the SIL push
// recovery demo replaces the default once the simulator and controller exist.
#include <CLI/CLI.hpp>
#include <iostream>

#include "hil/model_summary.hpp"

int main(int argc, char** argv) {
  CLI::App app{"iCub stepping push recovery: software-in-the-loop runner"};
  app.require_subcommand(0, 1);
  auto* summary = app.add_subcommand("model-summary", "Print the compiled-in model (default)");
  CLI11_PARSE(app, argc, argv);
  (void)summary;
  return icub::hil::print_model_summary(std::cout);
}
