// How the reports (bus load, timing, fault matrix) write JSON, through nlohmann::json: an
// ordered_json keeps the keys in the order the report sets them; dump() writes NaN and infinities
// as null and escapes quotes, backslashes and control characters; invalid UTF-8 in a name is
// replaced (U+FFFD) rather than thrown on. Configure or report time only (allocates).
#pragma once

#include <ostream>

#include <nlohmann/json.hpp>

namespace icub::hil {

using JsonReport = nlohmann::ordered_json;

// The report, indented by two spaces, and a newline.
inline void write_json_report(std::ostream& out, const JsonReport& report) {
  out << report.dump(2, ' ', false, JsonReport::error_handler_t::replace) << '\n';
}

}  // namespace icub::hil
