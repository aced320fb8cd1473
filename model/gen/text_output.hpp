// Text helpers shared by the header and URDF writers: exact number formatting, escaping, the
// provenance notice, and atomic file output.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace icub::model::gen {

// Where the model came from, as recorded in every output.
struct Provenance {
  std::string source_name;  // e.g. "model.urdf": reproducible, independent of the input path
  std::string sha256;       // of the input file bytes
};

// "%.17g" (round-trips exactly), negative zero written as zero.
std::string format_number(double v);
// format_number, plus ".0" where needed so that the text is a C++ double literal.
std::string format_cpp_double(double v);
// A C++ string literal, with quotes.
std::string cpp_string_literal(const std::string& s);
// Text safe inside an XML attribute value in double quotes.
std::string xml_attribute(const std::string& s);
// Text safe inside an XML comment (no "--").
std::string xml_comment_text(const std::string& s);

// The provenance and licence notice, as lines without comment markers.
std::vector<std::string> provenance_notice(const Provenance& source);

// Writes every (path, content) pair to a temporary file next to its target, then renames them
// all into place; on failure removes the temporaries and throws std::runtime_error naming the
// path. Missing parent folders are created.
void write_files_atomically(const std::vector<std::pair<std::string, std::string>>& files);

}  // namespace icub::model::gen
