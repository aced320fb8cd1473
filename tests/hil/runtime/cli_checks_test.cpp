// The command-line checks on a small CLI11 app: what each refuses, with the option in the message.
#include "hil/runtime/cli_checks.hpp"

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace icub::cli {
namespace {

struct Values {
  double time_s = -1.0;
  double gain = -1.0;
  int every = 1;
  std::uint64_t seed = 7;
  std::string csv, log, input;
};

// The parse's error message, "" when accepted.
std::string parse(std::vector<std::string> args, Values& v) {
  CLI::App app{"test"};
  app.add_option("--time", v.time_s)->check(positive(10.0, "s"));
  app.add_option("--gain", v.gain)->check(number_in(-1.0, 1.0));
  app.add_option("--every", v.every)->check(integer_in(1, 1000));
  app.add_option("--seed", v.seed)->check(seed());
  app.add_option("--csv", v.csv);
  app.add_option("--candump", v.log);
  app.add_option("experiment", v.input);
  app.parse_complete_callback([&app] { check_distinct_files(app); });
  args.insert(args.begin(), "test");
  std::vector<const char*> argv;
  for (const std::string& a : args) argv.push_back(a.c_str());
  try {
    app.parse(static_cast<int>(argv.size()), argv.data());
  } catch (const CLI::ParseError& e) {
    return e.what();
  }
  return "";
}

std::string error_of(std::vector<std::string> args) {
  Values v;
  return parse(std::move(args), v);
}

TEST(CliChecks, NumbersAreFiniteAndInsideTheirRange) {
  Values v;
  EXPECT_EQ(parse({"--time", "0.5", "--gain", "-1", "--every", "1000", "--seed", "0"}, v), "");
  EXPECT_EQ(v.time_s, 0.5);
  EXPECT_EQ(v.gain, -1.0);
  EXPECT_EQ(v.every, 1000);
  for (const char* bad : {"nan", "NaN", "inf", "-inf", "0", "10.5", "1e999", "", "1s"}) {
    EXPECT_EQ(error_of({"--time", bad}),
              std::string("--time: expected a number in (0, 10] s, got '") + bad + "'")
        << bad;
  }
  EXPECT_EQ(error_of({"--gain", "1.0000001"}),
            "--gain: expected a number in [-1, 1], got '1.0000001'");
  for (const char* bad : {"0", "1001", "2.5", "1e3", "nan", "99999999999999999999"}) {
    EXPECT_EQ(error_of({"--every", bad}),
              std::string("--every: expected an integer in [1, 1000], got '") + bad + "'")
        << bad;
  }
}

TEST(CliChecks, SeedsAreDigitsNeverAWrappedNegative) {
  Values v;
  EXPECT_EQ(parse({"--seed", "18446744073709551615"}, v), "");
  EXPECT_EQ(v.seed, 18446744073709551615ULL);
  for (const char* bad : {"-1", "18446744073709551616", "+3", "1.5", "nan"}) {
    EXPECT_EQ(
        error_of({"--seed", bad}),
        std::string("--seed: expected an integer in [0, 18446744073709551615], got '") + bad + "'")
        << bad;
  }
}

TEST(CliChecks, ARateIsOneOfItsValuesNeverEmpty) {
  int rate = 0;
  auto error = [&rate](const std::string& value) {
    CLI::App app{"test"};
    app.add_option("--rate", rate)->check(integer_of({100, 1000}, "Hz"));
    const char* argv[] = {"test", "--rate", value.c_str()};
    try {
      app.parse(3, argv);
    } catch (const CLI::ParseError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error("100"), "");
  EXPECT_EQ(rate, 100);
  for (const char* bad : {"", "500", "0", "-100", "1e3", "abc"}) {
    EXPECT_EQ(error(bad), std::string("--rate: expected one of 100, 1000 Hz, got '") + bad + "'")
        << bad;
  }
}

TEST(CliChecks, OutputsAreDistinctFilesAndNeverAnInput) {
  const std::string dir = ::testing::TempDir() + "/cli_checks";
  std::filesystem::create_directories(dir);
  const std::string input = dir + "/experiment.yaml";
  std::ofstream(input) << "experiment: {}\n";
  EXPECT_EQ(error_of({input, "--csv", dir + "/a.csv", "--candump", dir + "/a.log"}), "");
  EXPECT_EQ(error_of({"--csv", dir + "/a.csv", "--candump", dir + "/../cli_checks/a.csv"}),
            "--csv: names the same file as --candump ('" + dir +
                "/a.csv'): expected one file per output");
  EXPECT_EQ(error_of({input, "--candump", dir + "/./experiment.yaml"}),
            "--candump: names the input experiment ('" + input +
                "'): expected an output that does not overwrite an input");
  // A device takes any number of outputs.
  EXPECT_EQ(error_of({"--csv", "/dev/null", "--candump", "/dev/null"}), "");
}

}  // namespace
}  // namespace icub::cli
