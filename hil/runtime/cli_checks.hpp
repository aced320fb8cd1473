// Command-line number checks for CLI11 options: finite, inside a stated range, seeds as digits
// only. CLI11's own NonNegativeNumber and Range let "nan" through (every comparison with it is
// false) and an unsigned option takes "-1" as 2^64 - 1. An error names the option (CLI11 adds
// it) and the range: "--step-time: expected a number in [0.2, 2] s, got 'nan'". Header only, so
// that the libraries do not depend on CLI11.
#pragma once

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <initializer_list>
#include <string>
#include <system_error>
#include <vector>

#include <CLI/CLI.hpp>

#include "control/config_fields.hpp"

namespace icub::cli {

// A finite number in [lo, hi], or (lo, hi] with lo_open.
inline CLI::Validator number_in(double lo, double hi, const std::string& unit = "",
                                bool lo_open = false) {
  using config::Range;
  const std::string range = std::string(lo_open ? "(" : "[") + Range::format(lo) + ", " +
                            Range::format(hi) + "]" + (unit.empty() ? "" : " " + unit);
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        char* end = nullptr;
        errno = 0;
        const double x = std::strtod(text.c_str(), &end);
        const bool ok = !text.empty() && end != nullptr && *end == '\0' && errno != ERANGE &&
                        std::isfinite(x) && (lo_open ? x > lo : x >= lo) && x <= hi;
        return ok ? std::string() : "expected a number in " + range + ", got '" + text + "'";
      },
      "in " + range);
}
inline CLI::Validator positive(double hi, const std::string& unit = "") {
  return number_in(0.0, hi, unit, true);
}
inline CLI::Validator non_negative(double hi, const std::string& unit = "") {
  return number_in(0.0, hi, unit);
}

// An integer in [lo, hi], written in decimal digits with an optional leading '-'.
inline CLI::Validator integer_in(long long lo, long long hi) {
  const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        const std::size_t first = !text.empty() && text[0] == '-' ? 1 : 0;
        const bool digits = text.size() > first && text.size() <= first + 19 &&
                            text.find_first_not_of("0123456789", first) == std::string::npos;
        errno = 0;
        const long long x = digits ? std::strtoll(text.c_str(), nullptr, 10) : 0;
        const bool ok = digits && errno != ERANGE && x >= lo && x <= hi;
        return ok ? std::string() : "expected an integer in " + range + ", got '" + text + "'";
      },
      "in " + range);
}

// One of a few integers (a rate in Hz), in decimal digits: CLI::IsMember on an integer option lets
// an empty value through, which then reads as 0, the option's "not given".
inline CLI::Validator integer_of(std::initializer_list<long long> values,
                                 const std::string& unit = "") {
  std::string list;
  for (const long long v : values) list += (list.empty() ? "" : ", ") + std::to_string(v);
  const std::vector<long long> allowed(values);
  const std::string expected = "one of " + list + (unit.empty() ? "" : " " + unit);
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        const bool digits = !text.empty() && text.size() <= 18 &&
                            text.find_first_not_of("0123456789") == std::string::npos;
        const long long x = digits ? std::strtoll(text.c_str(), nullptr, 10) : -1;
        for (const long long v : allowed) {
          if (x == v) return std::string();
        }
        return "expected " + expected + ", got '" + text + "'";
      },
      expected);
}

// A seed: any 64-bit unsigned integer in decimal digits (never a negative one wrapped around).
inline CLI::Validator seed() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const bool digits = !text.empty() && text.size() <= 20 &&
                            text.find_first_not_of("0123456789") == std::string::npos;
        errno = 0;
        if (digits) (void)std::strtoull(text.c_str(), nullptr, 10);
        const bool ok = digits && errno != ERANGE;
        return ok ? std::string()
                  : "expected an integer in [0, 18446744073709551615], got '" + text + "'";
      },
      "in [0, 2^64 - 1]");
}

namespace detail {
inline bool same_file(const std::string& a, const std::string& b) {
  namespace fs = std::filesystem;
  std::error_code ec;
  // A device (/dev/null, /dev/stdout) may take several outputs.
  if (fs::is_character_file(a, ec)) return false;
  if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec);
  const fs::path ca = fs::weakly_canonical(fs::absolute(a), ec),
                 cb = fs::weakly_canonical(fs::absolute(b), ec);
  return !ec && ca == cb;
}
}  // namespace detail

// Refuses two of the subcommand's output options naming the same file, and an output naming one
// of its inputs (the run would overwrite the file it reads): throws CLI::ValidationError naming
// both options. For parse_complete_callback.
inline void check_distinct_files(const CLI::App& app,
                                 std::initializer_list<const char*> outputs = {"--csv", "--candump",
                                                                               "--plot", "--json",
                                                                               "--plant-csv"},
                                 std::initializer_list<const char*> inputs = {
                                     "experiment", "scenario", "scenarios", "topology",
                                     "--experiment", "--topology", "--config"}) {
  struct Named {
    std::string option, path;
    bool output;
  };
  std::vector<Named> files;
  auto collect = [&](std::initializer_list<const char*> names, bool output) {
    for (const char* name : names) {
      const CLI::Option* opt = nullptr;
      try {
        opt = app.get_option(name);
      } catch (const CLI::OptionNotFound&) {
        continue;
      }
      for (const std::string& path : opt->results()) {
        if (!path.empty()) files.push_back({name, path, output});
      }
    }
  };
  collect(outputs, true);
  collect(inputs, false);
  for (std::size_t i = 0; i < files.size(); ++i) {
    if (!files[i].output) continue;
    for (std::size_t k = 0; k < files.size(); ++k) {
      if (k == i || (files[k].output && k < i) || !detail::same_file(files[i].path, files[k].path))
        continue;
      throw CLI::ValidationError(
          files[i].option, files[k].output
                               ? "names the same file as " + files[k].option + " ('" +
                                     files[i].path + "'): expected one file per output"
                               : "names the input " + files[k].option + " ('" + files[k].path +
                                     "'): expected an output that does not overwrite an input");
    }
  }
}

// check_distinct_files on every subcommand of app, once it is parsed.
inline void check_files_of_every_subcommand(CLI::App& app) {
  for (CLI::App* sub : app.get_subcommands({})) {
    sub->parse_complete_callback([sub] { check_distinct_files(*sub); });
  }
}

}  // namespace icub::cli
