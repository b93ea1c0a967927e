// Config loading: YAML files (and --set overrides) into the plain config structs of each
// component. A struct describes itself with visit() (see core/common/config_fields.h); this
// file walks it against the YAML tree and turns every mistake into an error naming the file,
// the line, the key and what would have been accepted.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/common/config_fields.h"

namespace vantage::cfg {

// A configuration mistake; what() is the complete message for the user.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The closest of `candidates` to `word` by edit distance, or "" when none is close.
std::string closestMatch(const std::string& word, const std::vector<std::string>& candidates);

// A composed YAML tree and where each part of it came from.
class Source {
 public:
  Source() = default;
  // Parses a file; throws Error naming the file (and line) when it cannot be read or parsed.
  static Source fromFile(const std::string& file);
  static Source fromString(const std::string& text, const std::string& name);

  // Places the content of `file` at dotted `path` (e.g. "robot"), replacing what was there.
  void attach(const std::string& path, const std::string& file);
  // Applies an override "path.to.key=value" (value parsed as a YAML scalar or flow node).
  void set(const std::string& assignment);
  // Places a value at a dotted path (creating sections), e.g. a setting derived from another.
  void put(const std::string& path, const YAML::Node& value);

  const YAML::Node& root() const { return root_; }
  // The node at a dotted path, or an undefined node.
  YAML::Node at(const std::string& path) const;
  bool has(const std::string& path) const;
  // The file that the subtree at `path` came from (the nearest attached ancestor).
  const std::string& fileOf(const std::string& path) const;
  // How to name the place of a node in a message: "file:line" or "--set a.b=v".
  std::string where(const std::string& path, const YAML::Node& node) const;

 private:
  YAML::Node root_ = YAML::Node(YAML::NodeType::Map);
  std::string file_ = "<config>";
  std::map<std::string, std::string> attached_;   // path -> file
  std::map<std::string, std::string> overrides_;  // path -> assignment text
};

namespace detail {

template <class T>
struct IsVector : std::false_type {};
template <class T>
struct IsVector<std::vector<T>> : std::true_type {};
template <class T>
struct IsStringMap : std::false_type {};
template <class T>
struct IsStringMap<std::map<std::string, T>> : std::true_type {};

template <class T>
concept HasValidate = requires(const T& t) {
  { t.validate() } -> std::convertible_to<std::string>;
};

std::string join(const std::string& path, const std::string& key);
std::string describeRange(const Range& r, const char* unit);
std::string scalarText(const YAML::Node& n);

}  // namespace detail

// Reads one struct (and its sections) from the node at `path` of a Source.
class Reader {
 public:
  Reader(const Source& src, std::string path, YAML::Node node)
      : src_(src), path_(std::move(path)), node_(std::move(node)) {}

  template <class T>
  void field(const char* key, T& value, const char* help, Range range = {}, const char* unit = "") {
    (void)help;
    seen_.insert(key);
    if (!node_ || !node_.IsMap()) return;
    const YAML::Node n = std::as_const(node_)[key];
    if (!n) return;
    const std::string p = detail::join(path_, key);
    readValue(p, n, value, range, unit);
  }

  void field(const char* key, std::string& value, const char* help, const Choices& choices = {}) {
    (void)help;
    seen_.insert(key);
    if (!node_ || !node_.IsMap()) return;
    const YAML::Node n = std::as_const(node_)[key];
    if (!n) return;
    const std::string p = detail::join(path_, key);
    if (!n.IsScalar()) fail(p, n, std::string(key) + ": expected a string");
    value = n.Scalar();
    if (!choices.empty()) {
      bool ok = false;
      for (const auto& c : choices) ok = ok || c == value;
      if (!ok) {
        std::string list;
        for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
        std::string msg =
            std::string(key) + " = '" + value + "' is not allowed: use one of " + list;
        const std::string near = closestMatch(value, choices);
        if (!near.empty()) msg += " (did you mean '" + near + "'?)";
        fail(p, n, msg);
      }
    }
  }

  template <class S>
  void section(const char* key, S& sub) {
    seen_.insert(key);
    const std::string p = detail::join(path_, key);
    YAML::Node n = (node_ && node_.IsMap()) ? std::as_const(node_)[key] : YAML::Node();
    if (n && !n.IsMap() && !n.IsNull()) fail(p, n, std::string(key) + ": expected a mapping");
    read(src_, p, n, sub);
  }

  // A list of structs, e.g. `label_map: [{pattern: "chair*", label: chair}, ...]`.
  template <class S>
  void list(const char* key, std::vector<S>& items) {
    seen_.insert(key);
    if (!node_ || !node_.IsMap()) return;
    const YAML::Node n = std::as_const(node_)[key];
    if (!n) return;
    const std::string p = detail::join(path_, key);
    if (!n.IsSequence()) fail(p, n, std::string(key) + ": expected a list");
    items.clear();
    for (std::size_t i = 0; i < n.size(); ++i) {
      S item{};
      read(src_, p + "[" + std::to_string(i) + "]", n[i], item);
      items.push_back(std::move(item));
    }
  }

  // Reads `out` from node `n` (at `path`), then rejects unknown keys and runs validate().
  template <class S>
  static void read(const Source& src, const std::string& path, const YAML::Node& n, S& out) {
    Reader r(src, path, n);
    out.visit(r);
    r.rejectUnknownKeys();
    if constexpr (detail::HasValidate<S>) {
      const std::string err = out.validate();
      if (!err.empty()) {
        r.fail(path, n, (path.empty() ? std::string() : path + ": ") + err);
      }
    }
  }

  [[noreturn]] void fail(const std::string& path, const YAML::Node& n,
                         const std::string& msg) const {
    throw Error(src_.where(path, n) + ": " + msg);
  }

 private:
  void rejectUnknownKeys() const;

  template <class T>
  void readValue(const std::string& p, const YAML::Node& n, T& value, const Range& range,
                 const char* unit) {
    const std::string key = p.substr(p.find_last_of('.') + 1);
    if constexpr (std::is_same_v<T, bool>) {
      if (!n.IsScalar()) fail(p, n, key + ": expected true or false");
      const std::string s = n.Scalar();
      if (s == "true" || s == "True" || s == "yes" || s == "on") {
        value = true;
      } else if (s == "false" || s == "False" || s == "no" || s == "off") {
        value = false;
      } else {
        fail(p, n, key + ": expected true or false, got '" + s + "'");
      }
    } else if constexpr (std::is_arithmetic_v<T>) {
      double d = 0;
      if (!n.IsScalar() || !YAML::convert<double>::decode(n, d) || !std::isfinite(d)) {
        fail(p, n,
             key + ": expected a number" + (unit && *unit ? std::string(" (") + unit + ")" : "") +
                 ", got '" + detail::scalarText(n) + "'");
      }
      if constexpr (std::is_integral_v<T>) {
        if (d != std::floor(d))
          fail(p, n, key + ": expected a whole number, got '" + n.Scalar() + "'");
      }
      if (d < range.min || d > range.max) {
        fail(p, n,
             key + " = " + n.Scalar() + " is out of range: allowed " +
                 detail::describeRange(range, unit));
      }
      value = static_cast<T>(d);
    } else if constexpr (detail::IsVector<T>::value) {
      using E = typename T::value_type;
      if (!n.IsSequence()) fail(p, n, key + ": expected a list");
      T out;
      for (std::size_t i = 0; i < n.size(); ++i) {
        E e{};
        if constexpr (std::is_same_v<E, std::string>) {
          if (!n[i].IsScalar()) fail(p, n[i], key + ": expected a list of strings");
          e = n[i].Scalar();
        } else {
          readValue(p + "[" + std::to_string(i) + "]", n[i], e, range, unit);
        }
        out.push_back(e);
      }
      value = std::move(out);
    } else if constexpr (detail::IsStringMap<T>::value) {
      if (!n.IsMap()) fail(p, n, key + ": expected a mapping");
      T out;
      for (const auto& kv : n) {
        typename T::mapped_type e{};
        const std::string k = kv.first.Scalar();
        if constexpr (std::is_same_v<typename T::mapped_type, std::string>) {
          if (!kv.second.IsScalar()) fail(p, kv.second, key + "." + k + ": expected a string");
          e = kv.second.Scalar();
        } else {
          readValue(p + "." + k, kv.second, e, range, unit);
        }
        out.emplace(k, std::move(e));
      }
      value = std::move(out);
    } else {
      static_assert(sizeof(T) == 0, "unsupported config field type");
    }
  }

  const Source& src_;
  std::string path_;
  YAML::Node node_;
  std::set<std::string> seen_;
};

// Writes a struct back as YAML (the effective configuration of a run).
class Writer {
 public:
  explicit Writer(YAML::Emitter& out) : out_(out) {}

  template <class T>
  void field(const char* key, const T& value, const char* help, Range = {}, const char* = "") {
    (void)help;
    out_ << YAML::Key << key << YAML::Value;
    if constexpr (detail::IsVector<T>::value) {
      out_ << YAML::Flow << YAML::BeginSeq;
      for (const auto& e : value) out_ << e;
      out_ << YAML::EndSeq;
    } else if constexpr (detail::IsStringMap<T>::value) {
      out_ << YAML::BeginMap;
      for (const auto& [k, e] : value) out_ << YAML::Key << k << YAML::Value << e;
      out_ << YAML::EndMap;
    } else if constexpr (std::is_same_v<T, std::uint8_t> || std::is_same_v<T, std::int8_t>) {
      out_ << static_cast<int>(value);
    } else {
      out_ << value;
    }
  }
  void field(const char* key, const std::string& value, const char*, const Choices& = {}) {
    out_ << YAML::Key << key << YAML::Value << value;
  }
  template <class S>
  void section(const char* key, S& sub) {
    out_ << YAML::Key << key << YAML::Value << YAML::BeginMap;
    sub.visit(*this);
    out_ << YAML::EndMap;
  }
  template <class S>
  void list(const char* key, std::vector<S>& items) {
    out_ << YAML::Key << key << YAML::Value << YAML::BeginSeq;
    for (auto& it : items) {
      out_ << YAML::BeginMap;
      it.visit(*this);
      out_ << YAML::EndMap;
    }
    out_ << YAML::EndSeq;
  }

 private:
  YAML::Emitter& out_;
};

// Reads the struct at dotted `path` of `src` (the whole tree for ""); throws Error.
template <class T>
void load(const Source& src, T& out, const std::string& path = "") {
  Reader::read(src, path, path.empty() ? src.root() : src.at(path), out);
}

// Loads a struct from one file (with optional overrides); throws Error.
template <class T>
T loadFile(const std::string& file, const std::vector<std::string>& overrides = {}) {
  Source src = Source::fromFile(file);
  for (const auto& s : overrides) src.set(s);
  T out{};
  load(src, out);
  return out;
}

// The YAML text of a struct.
template <class T>
std::string dump(T& cfg) {
  YAML::Emitter e;
  e.SetDoublePrecision(15);
  e.SetFloatPrecision(7);
  e << YAML::BeginMap;
  Writer w(e);
  cfg.visit(w);
  e << YAML::EndMap;
  return e.c_str();
}

}  // namespace vantage::cfg
