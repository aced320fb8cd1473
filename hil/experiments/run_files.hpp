// Configure-time helpers of the hil commands: output files checked before a run, a temporary CSV
// for a plot, the plot scripts run with Debian's python3, fault names. Allocate and throw.
#pragma once

#include <cstdint>
#include <ostream>
#include <string>
#include <string_view>

namespace icub::hil {

// Throws std::runtime_error "<path>: cannot open the <what> for writing" unless path can be
// opened for writing; leaves no new file behind.
void check_writable(const std::string& path, const char* what);

// A temporary CSV file (for a plot when no --csv was asked for), removed by the destructor.
class TempCsv {
 public:
  explicit TempCsv(const char* stem);  // /tmp/<stem>-XXXXXX.csv; throws when it cannot
  ~TempCsv();
  TempCsv(const TempCsv&) = delete;
  TempCsv& operator=(const TempCsv&) = delete;
  const std::string& path() const noexcept { return path_; }

 private:
  std::string path_;
};

// Runs `python3 <script> <args...>` (the interpreter CMake found). True when it exits 0; false
// with a warning on err (prefixed by command) when there is no interpreter or the script exits 3
// (its code for "matplotlib missing"); throws std::runtime_error when the script fails otherwise.
[[nodiscard]] bool run_plot_script(const std::string& script, const std::string& csv_path,
                                   const std::string& png_path, const char* command,
                                   std::ostream& err);

// "none" or the set bits of a control::FaultBit mask as "a|b".
std::string fault_names(std::uint32_t faults);

// A plot tool, hil/plots/<file> of the data directory (hil/runtime/data_dir.hpp: installed or the
// source tree); throws std::runtime_error when it is not there.
std::string plot_script(std::string_view file);

// The directory of the shipped fault scenarios, hil/experiments/faults/ of the data directory.
std::string hil_faults_dir();

}  // namespace icub::hil
