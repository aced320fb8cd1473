// The file and document rules shared by every configuration reader: what is refused, and that the
// message names the file, the line and the field.
#include "firmware_if/yaml_reader.hpp"

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <sys/stat.h>

namespace icub::yaml {
namespace {

std::string document_error(const std::string& text) {
  try {
    load_document(text, "in.yaml");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

std::string file_error(const std::string& path) {
  try {
    read_text_file(path, "test file");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

std::string temp_path(const std::string& name) { return ::testing::TempDir() + "/" + name; }

std::string write_file(const std::string& name, const std::string& text) {
  const std::string path = temp_path(name);
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

TEST(YamlDocument, AcceptsOneMapWithDistinctKeys) {
  const YAML::Node n = load_document("a: 1\nb:\n  - {c: 2, d: 3}\n  - {c: 4}\n", "in.yaml");
  EXPECT_EQ(n["b"][1]["c"].as<int>(), 4);
  // The same key in sibling maps is not a duplicate.
  EXPECT_EQ(document_error("x: {k: 1}\ny: {k: 2}\n"), "");
}

TEST(YamlDocument, RefusesEmptyAndCommentOnlyText) {
  const std::string empty =
      "in.yaml: (top level): found nothing (an empty or comment-only file), expected a map of "
      "sections";
  EXPECT_EQ(document_error(""), empty);
  EXPECT_EQ(document_error("# only a comment\n\n   \n"), empty);
  EXPECT_EQ(document_error("---\n"),
            "in.yaml: (top level): found nothing, expected a map of sections");
  EXPECT_EQ(document_error("{}\n"),
            "in.yaml: (top level): found an empty map, expected a map of sections");
  EXPECT_EQ(document_error("- a\n"),
            "in.yaml: (top level): found a list, expected a map of sections");
  EXPECT_EQ(document_error("word\n"),
            "in.yaml: (top level): found 'word', expected a map of sections");
}

TEST(YamlDocument, RefusesASecondDocument) {
  EXPECT_EQ(document_error("a: 1\n---\nb: 2\n"),
            "in.yaml:2:1: (top level): found a second YAML document, expected one document per "
            "file");
  EXPECT_NE(document_error("a: 1\n...\n---\n").find("a second YAML document"), std::string::npos);
}

TEST(YamlDocument, RefusesADuplicateKeyAtAnyDepthNamingBothLines) {
  EXPECT_EQ(document_error("a: 1\nb: 2\na: 3\n"),
            "in.yaml:3:1: a: found 'a' a second time (first at line 1), expected each key once");
  EXPECT_EQ(document_error("s:\n  t:\n    u: 1\n    u: 2\n"),
            "in.yaml:4:5: s.t.u: found 'u' a second time (first at line 3), expected each key "
            "once");
  EXPECT_EQ(document_error("l:\n  - {k: 1}\n  - {k: 1, k: 2}\n"),
            "in.yaml:3:12: l[1].k: found 'k' a second time (first at line 3), expected each key "
            "once");
}

TEST(YamlDocument, RefusesKeysThatAreNotNamesAndAnchors) {
  EXPECT_EQ(document_error("? [1, 2]\n: 3\n"),
            "in.yaml:1:3: (top level): found a list or map as a key, expected a name");
  EXPECT_EQ(document_error("a: 1\n: 2\n"),
            "in.yaml:2:1: (top level): found an empty key, expected a name");
  EXPECT_NE(document_error("a: &x 1\nb: *x\n").find("in.yaml:1:4: a: found an anchor"),
            std::string::npos);
}

TEST(YamlDocument, SyntaxErrorsNameTheLine) {
  EXPECT_NE(document_error("a: [1, 2\n").find("in.yaml:2:1: YAML syntax error"), std::string::npos);
  // Nesting deep enough to exhaust a recursive parser is a syntax error too.
  EXPECT_NE(document_error("a: " + std::string(100000, '[') + "\n").find("in.yaml:"),
            std::string::npos);
}

TEST(YamlFile, ReadsARegularFile) {
  EXPECT_EQ(read_text_file(write_file("ok.yaml", "a: 1\n"), "test file"), "a: 1\n");
}

TEST(YamlFile, RefusesAMissingFileADirectoryAFifoAndADevice) {
  EXPECT_EQ(file_error("/nonexistent/x.yaml"),
            "/nonexistent/x.yaml: cannot open the test file (missing or unreadable: No such file "
            "or directory)");
  std::filesystem::create_directories(temp_path("dir.yaml"));
  EXPECT_EQ(file_error(temp_path("dir.yaml")),
            temp_path("dir.yaml") + ": expected the test file, got a directory");
  const std::string fifo = temp_path("fifo.yaml");
  std::filesystem::remove(fifo);
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_EQ(file_error(fifo), fifo + ": expected the test file, got a FIFO");  // without blocking
  EXPECT_EQ(file_error("/dev/null"), "/dev/null: expected the test file, got a character device");
}

TEST(YamlFile, RefusesLargeFilesNulBytesAndACutLastLine) {
  const std::string big = write_file("big.yaml", std::string(kMaxFileBytes + 1, '\n'));
  EXPECT_EQ(file_error(big), big +
                                 ": expected the test file of at most 1048576 bytes, got a "
                                 "larger file");
  const std::string at_limit = write_file("limit.yaml", std::string(kMaxFileBytes, '\n'));
  EXPECT_EQ(file_error(at_limit), "");
  const std::string nul = write_file("nul.yaml", std::string("a: 1\nb: \0\n", 10));
  EXPECT_EQ(file_error(nul), nul + ":2: expected the test file as text, got a NUL byte");
  const std::string cut = write_file("cut.yaml", "a: 1\nb: 0.");
  EXPECT_EQ(file_error(cut), cut +
                                 ":2: expected the test file to end with a newline, got a last "
                                 "line without one (cut short?)");
}

// Integers as YAML 1.2 spells them: a leading 0 is still decimal (yaml-cpp's conversion alone
// reads "010" as octal eight), 0x is hexadecimal; seeds are decimal digits.
TEST(YamlNumbers, IntegersAreDecimalOrHexNeverOctal) {
  const Reader r("in.yaml");
  EXPECT_EQ(r.integer_in(YAML::Load("010"), "n", 0, 100), 10);
  EXPECT_EQ(r.integer_in(YAML::Load("-07"), "n", -100, 100), -7);
  EXPECT_EQ(r.integer_in(YAML::Load("0x10"), "n", 0, 100), 16);
  EXPECT_EQ(r.unsigned_integer(YAML::Load("010"), "seed"), 10u);
  for (const char* bad : {"08x", "0o10", "1e3", "1.0", "", "0x", "9223372036854775808"}) {
    EXPECT_THROW(r.integer_in(YAML::Load(std::string("n: '") + bad + "'")["n"], "n", -1000, 1000),
                 std::runtime_error)
        << bad;
  }
  long long x = 0;
  EXPECT_TRUE(decode_integer(YAML::Load("+5"), x));
  EXPECT_EQ(x, 5);
}

}  // namespace
}  // namespace icub::yaml
