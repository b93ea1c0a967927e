#include "firmware/config/config.h"

#include <algorithm>
#include <fstream>
#include <iomanip>
#include <limits>

namespace vantage::cfg {
namespace {

std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
      // Adjacent transposition ("rnage" vs "range") counts as one edit.
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        cur[j] = std::min(cur[j], prev[j - 1]);  // approximation of OSA distance
      }
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::vector<std::string> splitPath(const std::string& path) {
  std::vector<std::string> parts;
  std::string cur;
  for (char c : path) {
    if (c == '.') {
      parts.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty() || !parts.empty()) parts.push_back(cur);
  return parts;
}

YAML::Node parseFile(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw Error(file + ": cannot open the file");
  try {
    YAML::Node n = YAML::Load(in);
    if (n.IsNull()) return YAML::Node(YAML::NodeType::Map);
    if (!n.IsMap()) throw Error(file + ":1: expected a mapping of keys at the top level");
    return n;
  } catch (const YAML::Exception& e) {
    throw Error(file + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
}

}  // namespace

std::string closestMatch(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = std::numeric_limits<std::size_t>::max();
  for (const auto& c : candidates) {
    const std::size_t d = editDistance(word, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  const std::size_t limit = std::max<std::size_t>(2, word.size() / 3);
  return best_d <= limit ? best : std::string();
}

Source Source::fromFile(const std::string& file) {
  Source s;
  s.file_ = file;
  s.root_ = parseFile(file);
  return s;
}

Source Source::fromString(const std::string& text, const std::string& name) {
  Source s;
  s.file_ = name;
  try {
    s.root_ = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw Error(name + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
  if (s.root_.IsNull()) s.root_ = YAML::Node(YAML::NodeType::Map);
  if (!s.root_.IsMap()) throw Error(name + ":1: expected a mapping of keys at the top level");
  return s;
}

void Source::attach(const std::string& path, const std::string& file) {
  YAML::Node content = parseFile(file);
  const auto parts = splitPath(path);
  if (parts.empty()) throw Error("attach: empty path for " + file);
  YAML::Node cur = root_;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    if (!cur[parts[i]] || !cur[parts[i]].IsMap()) cur[parts[i]] = YAML::Node(YAML::NodeType::Map);
    cur.reset(cur[parts[i]]);
  }
  cur[parts.back()] = content;
  attached_[path] = file;
}

void Source::set(const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw Error("--set " + assignment + ": expected path.to.key=value");
  }
  const std::string path = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  YAML::Node value;
  try {
    value = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw Error("--set " + assignment + ": the value is not valid YAML: " + e.msg);
  }
  if (!value.IsDefined() || value.IsNull()) value = YAML::Node(text);
  const auto parts = splitPath(path);
  YAML::Node cur = root_;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    if (parts[i].empty()) throw Error("--set " + assignment + ": empty key in the path");
    if (!cur[parts[i]]) cur[parts[i]] = YAML::Node(YAML::NodeType::Map);
    if (!cur[parts[i]].IsMap()) {
      throw Error("--set " + assignment + ": '" + parts[i] + "' is a value, not a section");
    }
    cur.reset(cur[parts[i]]);
  }
  cur[parts.back()] = value;
  overrides_[path] = assignment;
}

void Source::put(const std::string& path, const YAML::Node& value) {
  const auto parts = splitPath(path);
  if (parts.empty()) throw Error("put: empty path");
  YAML::Node cur = root_;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    if (!cur[parts[i]] || !cur[parts[i]].IsMap()) cur[parts[i]] = YAML::Node(YAML::NodeType::Map);
    cur.reset(cur[parts[i]]);
  }
  cur[parts.back()] = YAML::Clone(value);
}

YAML::Node Source::at(const std::string& path) const {
  if (path.empty()) return root_;
  // Const access throughout: yaml-cpp's non-const operator[] would insert the keys it looks up.
  YAML::Node cur = root_;
  for (const auto& p : splitPath(path)) {
    const YAML::Node& c = cur;
    if (!c.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
    const YAML::Node next = c[p];
    if (!next.IsDefined()) return YAML::Node(YAML::NodeType::Undefined);
    cur.reset(next);
  }
  return cur;
}

bool Source::has(const std::string& path) const { return at(path).IsDefined(); }

const std::string& Source::fileOf(const std::string& path) const {
  const std::string* best = &file_;
  std::size_t best_len = 0;
  for (const auto& [p, f] : attached_) {
    const bool prefix = path == p || (path.size() > p.size() && path.compare(0, p.size(), p) == 0 &&
                                      (path[p.size()] == '.' || path[p.size()] == '['));
    if (prefix && p.size() >= best_len) {
      best = &f;
      best_len = p.size();
    }
  }
  return *best;
}

std::string Source::where(const std::string& path, const YAML::Node& node) const {
  for (const auto& [p, a] : overrides_) {
    if (path == p ||
        (path.size() > p.size() && path.compare(0, p.size(), p) == 0 && path[p.size()] == '.')) {
      return "--set " + a;
    }
  }
  std::string w = fileOf(path);
  if (node.IsDefined() && node.Mark().line >= 0) w += ":" + std::to_string(node.Mark().line + 1);
  return w;
}

void Reader::rejectUnknownKeys() const {
  if (!node_ || !node_.IsMap()) return;
  const std::vector<std::string> known(seen_.begin(), seen_.end());
  for (const auto& kv : node_) {
    const std::string key = kv.first.Scalar();
    if (seen_.count(key)) continue;
    std::string msg = "unknown key '" + key + "'";
    if (!path_.empty()) msg += " in '" + path_ + "'";
    const std::string near = closestMatch(key, known);
    if (!near.empty()) msg += " (did you mean '" + near + "'?)";
    // Point at the key itself: its own mark carries the line.
    throw Error(src_.where(detail::join(path_, key), kv.first) + ": " + msg);
  }
}

namespace detail {

std::string join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

std::string describeRange(const Range& r, const char* unit) {
  auto num = [](double v) {
    std::ostringstream s;
    s << std::setprecision(10) << v;
    return s.str();
  };
  const double big = std::numeric_limits<double>::max();
  std::string u = (unit && *unit) ? std::string(" ") + unit : std::string();
  if (r.min <= -big && r.max >= big) return "any number" + u;
  if (r.min <= -big) return "at most " + num(r.max) + u;
  if (r.max >= big) return "at least " + num(r.min) + u;
  return num(r.min) + " to " + num(r.max) + u;
}

std::string scalarText(const YAML::Node& n) {
  if (n.IsScalar()) return n.Scalar();
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a mapping";
  return "nothing";
}

}  // namespace detail
}  // namespace vantage::cfg
