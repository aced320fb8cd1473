#include "firmware_if/yaml_reader.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <map>
#include <sstream>
#include <unistd.h>
#include <vector>

#include <sys/stat.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>

namespace icub::yaml {

namespace {

std::string file_kind(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

// Closes the descriptor on every path out of read_text_file.
struct Fd {
  int fd;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

std::string at(const std::string& source, const YAML::Mark& m) {
  if (m.line < 0) return source;
  return source + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1);
}

[[noreturn]] void syntax_error(const std::string& source, const YAML::Exception& e) {
  throw std::runtime_error(at(source, e.mark) + ": YAML syntax error: " + e.msg);
}

// One pass over the parser's events, before the document is built: the rules yaml-cpp's loader
// does not enforce (it keeps both entries of a duplicate key and answers lookups with the first).
class StrictScan final : public YAML::EventHandler {
 public:
  explicit StrictScan(const std::string& source) : source_(source) {}

  int documents = 0;
  bool top_has_key = false;
  std::string top = "nothing (an empty or comment-only file)";  // what the document holds

  void OnDocumentStart(const YAML::Mark& m) override {
    if (++documents > 1) {
      fail(m, "(top level)", "a second YAML document", "one document per file");
    }
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& m, YAML::anchor_t anchor) override {
    node(m, anchor, nullptr, false);
  }
  void OnAlias(const YAML::Mark& m, YAML::anchor_t) override {
    fail(m, path(), "an alias", "plain values (anchors and aliases are not used in these files)");
  }
  void OnScalar(const YAML::Mark& m, const std::string&, YAML::anchor_t anchor,
                const std::string& value) override {
    node(m, anchor, &value, false);
  }
  void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t anchor,
                       YAML::EmitterStyle::value) override {
    node(m, anchor, nullptr, true);
    frames_.push_back(Frame{false, {}, true, {}, 0});
  }
  void OnSequenceEnd() override { end_container(); }
  void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t anchor,
                  YAML::EmitterStyle::value) override {
    node(m, anchor, nullptr, true);
    if (frames_.empty()) top = "an empty map";
    frames_.push_back(Frame{true, {}, true, {}, 0});
  }
  void OnMapEnd() override { end_container(); }

 private:
  struct Frame {
    bool map;
    std::map<std::string, int> key_lines;  // key -> its line (1-based)
    bool want_key;                         // maps: the next node is a key
    std::string key;                       // maps: the key of the value being read
    std::size_t index;                     // sequences: the item being read
  };

  std::string path() const {
    std::string p;
    for (const Frame& f : frames_) {
      if (f.map) {
        if (f.want_key) break;
        if (!p.empty()) p += '.';
        p += f.key;
      } else {
        p += '[';
        p += std::to_string(f.index);
        p += ']';
      }
    }
    return p.empty() ? "(top level)" : p;
  }

  [[noreturn]] void fail(const YAML::Mark& m, const std::string& field, const std::string& found,
                         const std::string& expected) const {
    throw std::runtime_error(at(source_, m) + ": " + field + ": found " + found + ", expected " +
                             expected);
  }

  // A node starts: a key or a value of the innermost container.
  void node(const YAML::Mark& m, YAML::anchor_t anchor, const std::string* scalar, bool container) {
    if (anchor != YAML::NullAnchor) {
      fail(m, path(), "an anchor",
           "plain values (anchors and aliases are not used in these files)");
    }
    if (frames_.empty()) {
      top = scalar != nullptr ? "'" + *scalar + "'" : container ? "a list" : "nothing";
    }
    if (frames_.empty() || !frames_.back().map || !frames_.back().want_key) {
      if (!container) value_done();
      return;
    }
    Frame& f = frames_.back();
    if (scalar == nullptr || container || scalar->empty()) {
      fail(m, path(), container ? "a list or map as a key" : "an empty key", "a name");
    }
    const auto [it, inserted] = f.key_lines.emplace(*scalar, m.line + 1);
    if (!inserted) {
      f.want_key = false;
      f.key = *scalar;
      fail(m, path(),
           "'" + *scalar + "' a second time (first at line " + std::to_string(it->second) + ")",
           "each key once");
    }
    if (frames_.size() == 1) top_has_key = true;
    f.want_key = false;
    f.key = *scalar;
  }

  // The value of the innermost container's current entry is complete.
  void value_done() {
    if (frames_.empty()) return;
    Frame& f = frames_.back();
    if (f.map) {
      f.want_key = true;
    } else {
      ++f.index;
    }
  }

  void end_container() {
    frames_.pop_back();
    value_done();
  }

  const std::string& source_;
  std::vector<Frame> frames_;
};

}  // namespace

std::string read_text_file(const std::string& path, const char* what) {
  const Fd file{::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY | O_NONBLOCK)};
  if (file.fd < 0) {
    throw std::runtime_error(path + ": cannot open the " + what +
                             " (missing or unreadable: " + std::strerror(errno) + ")");
  }
  struct stat st {};
  if (::fstat(file.fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    throw std::runtime_error(path + ": expected the " + what + ", got " + file_kind(st.st_mode));
  }
  // Read to the limit and one byte more: files whose size stat does not tell are bounded too.
  std::string text;
  char buf[65536];
  while (text.size() <= kMaxFileBytes) {
    const ssize_t n = ::read(file.fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      throw std::runtime_error(path + ": cannot read the " + what + " (" + std::strerror(errno) +
                               ")");
    }
    if (n == 0) break;
    text.append(buf, static_cast<std::size_t>(n));
  }
  if (text.size() > kMaxFileBytes) {
    throw std::runtime_error(path + ": expected the " + what + " of at most " +
                             std::to_string(kMaxFileBytes) + " bytes, got a larger file");
  }
  const std::size_t nul = text.find('\0');
  if (nul != std::string::npos) {
    const auto line = 1 + std::count(text.begin(), text.begin() + static_cast<long>(nul), '\n');
    throw std::runtime_error(path + ":" + std::to_string(line) + ": expected the " + what +
                             " as text, got a NUL byte");
  }
  if (!text.empty() && text.back() != '\n') {
    const auto lines = 1 + std::count(text.begin(), text.end(), '\n');
    throw std::runtime_error(path + ":" + std::to_string(lines) + ": expected the " + what +
                             " to end with a newline, got a last line without one (cut short?)");
  }
  return text;
}

YAML::Node load_document(const std::string& text, const std::string& source,
                         const std::string& expected) {
  try {
    std::istringstream in(text);
    YAML::Parser parser(in);
    StrictScan scan(source);
    while (parser.HandleNextDocument(scan)) {
    }
    if (!scan.top_has_key) {
      throw std::runtime_error(source + ": (top level): found " + scan.top + ", expected " +
                               expected);
    }
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    syntax_error(source, e);
  }
}

}  // namespace icub::yaml
