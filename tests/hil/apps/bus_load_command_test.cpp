// `icub-controller bus-load` (hil/apps/bus_load_command.hpp): exit codes, the table, the JSON
// report.
#include "hil/apps/bus_load_command.hpp"

#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "firmware_if/topology.hpp"

namespace icub::hil {
namespace {

struct CommandRun {
  int code;
  std::string out, err;
};

CommandRun run(const BusLoadOptions& o) {
  std::ostringstream out, err;
  const int code = bus_load_command(o, out, err);
  return {code, out.str(), err.str()};
}

std::string write(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

TEST(BusLoadCommand, DefaultTopologyPasses) {
  BusLoadOptions o;
  o.json_path = ::testing::TempDir() + "bus_load.json";
  const CommandRun r = run(o);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(
      r.out.find("left_arm                4      680.4       54.0        5.4      739.8    74.0"),
      std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("silent joint board                 12.0 ms"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("every bus within its limit"), std::string::npos);
  std::ifstream file(o.json_path);
  const nlohmann::json json = nlohmann::json::parse(file);  // throws on invalid JSON
  EXPECT_EQ(json.at("control_rate_hz"), 1000);
  const nlohmann::json& buses = json.at("buses");
  ASSERT_EQ(buses.size(), 9u);
  bool feet = false, arm = false;
  for (const nlohmann::json& b : buses) {
    feet = feet || b.at("name") == "feet_ft";
    if (b.at("name") == "left_arm") {
      arm = true;
      EXPECT_NEAR(b.at("load").get<double>(), 0.7398, 5e-5);
      EXPECT_EQ(b.at("over_limit"), false);
      EXPECT_FALSE(b.at("streams").empty());
      EXPECT_TRUE(b.at("streams").at(0).at("class").is_string());
    }
  }
  EXPECT_TRUE(feet);
  EXPECT_TRUE(arm);
  EXPECT_FALSE(json.at("detection_bounds").empty());
}

TEST(BusLoadCommand, OverTheLimitExitsOne) {
  BusLoadOptions o;
  o.limit = 0.7;  // the arms' 74% is now too much
  CommandRun r = run(o);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(
      r.out.find(
          "left_arm                4      680.4       54.0        5.4      739.8    74.0     70"),
      std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("OVER THE LIMIT"), std::string::npos);
  EXPECT_NE(r.out.find("2 bus(es) above the load limit: refused"), std::string::npos);
  // The same from a file's own load_limit.
  std::string yaml = firmware_if::default_topology_yaml();
  yaml.replace(yaml.find("interface: can1"), 15, "interface: can1\n    load_limit: 0.5");
  o = {};
  o.topology_path = write("limit.yaml", yaml);
  r = run(o);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("1 bus(es) above"), std::string::npos) << r.out;
}

TEST(BusLoadCommand, BadFileExitsTwoNamingIt) {
  BusLoadOptions o;
  o.topology_path = write("bad.yaml", "control_rate_hz: fast\n");
  CommandRun r = run(o);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find(o.topology_path +
                       ":1:18: control_rate_hz: found 'fast', expected a number in [1, 10000] Hz"),
            std::string::npos)
      << r.err;
  o.topology_path = "/nonexistent.yaml";
  r = run(o);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("/nonexistent.yaml: cannot open"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace icub::hil
