// hil/runtime/json_report.hpp: what the reports write parses back as JSON whatever their strings
// and numbers hold: quotes, backslashes and control characters in names and values come back as
// they were, NaN and infinities become null, invalid UTF-8 is replaced, keys keep their order.
#include "hil/runtime/json_report.hpp"

#include <limits>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace icub::hil {
namespace {

std::string written(const JsonReport& report) {
  std::ostringstream out;
  write_json_report(out, report);
  return out.str();
}

TEST(JsonReport, ControlCharactersAndNonFiniteNumbersParseBack) {
  const std::string name = std::string("q\"b\\s\n\t\r\x01\x1f") + '\0' + "\x7f end";
  JsonReport report;
  report["name"] = name;
  report[name] = 1;  // a key with the same characters
  report["nan"] = std::numeric_limits<double>::quiet_NaN();
  report["inf"] = std::numeric_limits<double>::infinity();
  report["minus_inf"] = -std::numeric_limits<double>::infinity();
  report["rows"] =
      JsonReport::array({{{"x", 0.1}, {"y", std::numeric_limits<double>::quiet_NaN()}}});
  const std::string text = written(report);
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n');
  for (const char c : text) {
    EXPECT_FALSE(c >= 0 && c < 0x20 && c != '\n') << "raw control character " << int(c);
  }
  const nlohmann::json back = nlohmann::json::parse(text);
  EXPECT_EQ(back.at("name").get<std::string>(), name);
  EXPECT_EQ(back.at(name), 1);
  EXPECT_TRUE(back.at("nan").is_null());
  EXPECT_TRUE(back.at("inf").is_null());
  EXPECT_TRUE(back.at("minus_inf").is_null());
  EXPECT_EQ(back.at("rows").at(0).at("x"), 0.1);
  EXPECT_TRUE(back.at("rows").at(0).at("y").is_null());
}

TEST(JsonReport, InvalidUtf8IsReplacedAndKeysKeepTheirOrder) {
  JsonReport report;
  report["zeta"] = std::string("bad \xff\xfe bytes");
  report["alpha"] = 2;
  const std::string text = written(report);
  const nlohmann::json back = nlohmann::json::parse(text);
  EXPECT_EQ(back.at("zeta").get<std::string>(), "bad \xEF\xBF\xBD\xEF\xBF\xBD bytes");
  EXPECT_LT(text.find("\"zeta\""), text.find("\"alpha\""));
}

}  // namespace
}  // namespace icub::hil
