#include "hil/experiments/run_files.hpp"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <spawn.h>
#include <stdexcept>
#include <unistd.h>
#include <utility>
#include <vector>

#include <sys/wait.h>

#include "control/command.hpp"
#include "hil/runtime/data_dir.hpp"

extern char** environ;

namespace icub::hil {

namespace {
constexpr int kScriptNoMatplotlib = 3;  // the plot scripts' exit status without matplotlib
}

void check_writable(const std::string& path, const char* what) {
  const bool existed = std::filesystem::exists(path);
  {
    std::ofstream f(path, std::ios::binary | std::ios::app);
    if (!f) throw std::runtime_error(path + ": cannot open the " + what + " for writing");
  }
  if (!existed) std::filesystem::remove(path);
}

TempCsv::TempCsv(const char* stem) {
  std::string pattern =
      (std::filesystem::temp_directory_path() / (std::string(stem) + "-XXXXXX.csv")).string();
  const int fd = mkstemps(pattern.data(), 4);
  if (fd < 0) throw std::runtime_error("cannot create a temporary CSV file for the plot");
  close(fd);
  path_ = std::move(pattern);
}

TempCsv::~TempCsv() {
  std::error_code ec;
  std::filesystem::remove(path_, ec);
}

std::string plot_script(std::string_view file) {
  return data_path(std::string("hil/plots/").append(file)).string();
}

std::string hil_faults_dir() { return data_path("hil/experiments/faults").string(); }

bool run_plot_script(const std::string& script, const std::string& csv_path,
                     const std::string& png_path, const char* command, std::ostream& err) {
#ifdef ICUB_PYTHON3
  const std::string python = ICUB_PYTHON3;
  std::vector<std::string> args = {python, script, csv_path, png_path};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, python.c_str(), nullptr, nullptr, argv.data(), environ);
  if (rc != 0) {
    err << command << ": warning: cannot run " << python << " (" << std::strerror(rc)
        << "): no plot\n";
    return false;
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw std::runtime_error("--plot: waitpid failed");
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return true;
  if (WIFEXITED(status) && WEXITSTATUS(status) == kScriptNoMatplotlib) {
    err << command << ": warning: " << python
        << " cannot import matplotlib (Debian: apt-get install python3-matplotlib): no plot\n";
    return false;
  }
  throw std::runtime_error("--plot: " + script + " failed (see its message above)");
#else
  (void)script;
  (void)csv_path;
  (void)png_path;
  err << command << ": warning: built without a Python 3 interpreter: no plot\n";
  return false;
#endif
}

std::string fault_names(std::uint32_t faults) {
  if (faults == 0) return "none";
  static constexpr std::pair<std::uint32_t, const char*> kNames[] = {
      {control::kFaultInvalidJoint, "invalid_joint"},
      {control::kFaultInvalidImu, "invalid_imu"},
      {control::kFaultInvalidFt, "invalid_ft"},
      {control::kFaultStaleSensor, "stale_sensor"},
      {control::kFaultQpInfeasible, "qp_infeasible"},
      {control::kFaultTorqueSolve, "torque_solve"},
      {control::kFaultFall, "fall"},
      {control::kFaultStepTimeout, "step_timeout"}};
  std::string s;
  for (const auto& [bit, name] : kNames) {
    if (!(faults & bit)) continue;
    if (!s.empty()) s += '|';
    s += name;
  }
  return s;
}

}  // namespace icub::hil
