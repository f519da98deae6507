#include "executive/profile.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "executive/profile_fields.h"

namespace pickplace::executive {
namespace {

// Reads overrides from a YAML mapping: a key the profile does not have, or a value of the wrong
// type, is an error naming the key's path.
class YamlReader {
 public:
  YamlReader(const YAML::Node& root, std::string source) : source_(std::move(source)) {
    if (!root.IsMap()) Fail("", "expected a mapping of parameter groups");
    stack_.push_back({root, "", {}});
  }

  template <class T>
  void operator()(const char* key, T& value) {
    Level& level = stack_.back();
    level.seen.insert(key);
    const YAML::Node node = level.node[key];
    if (!node) return;
    Read(node, Path(key), &value);
  }

  template <class F>
  void Group(const char* key, F&& body) {
    Level& level = stack_.back();
    level.seen.insert(key);
    const YAML::Node node = level.node[key];
    if (!node) {
      // Nothing to override here; still walk it so that nested keys are known.
      stack_.push_back({YAML::Node(YAML::NodeType::Map), Path(key), {}});
    } else {
      if (!node.IsMap()) Fail(Path(key), "expected a mapping");
      stack_.push_back({node, Path(key), {}});
    }
    body();
    Finish();
  }

  // Rejects the keys of the innermost mapping that no parameter claimed, and leaves it.
  void Finish() {
    const Level& level = stack_.back();
    for (const auto& kv : level.node) {
      const std::string k = kv.first.as<std::string>();
      if (!level.seen.count(k)) {
        std::string known;
        for (const auto& s : level.seen) known += (known.empty() ? "" : ", ") + s;
        Fail(level.path.empty() ? k : level.path + "." + k,
             "unknown key (known here: " + known + ")");
      }
    }
    stack_.pop_back();
  }

 private:
  struct Level {
    YAML::Node node;
    std::string path;
    std::set<std::string> seen;
  };

  std::string Path(const char* key) const {
    return stack_.back().path.empty() ? key : stack_.back().path + "." + key;
  }

  [[noreturn]] void Fail(const std::string& path, const std::string& why) const {
    throw std::invalid_argument(source_ + (path.empty() ? "" : ": " + path) + ": " + why);
  }

  template <class T>
  T Scalar(const YAML::Node& node, const std::string& path, const char* what) const {
    if (!node.IsScalar()) Fail(path, std::string("expected ") + what);
    try {
      return node.as<T>();
    } catch (const YAML::Exception&) {
      Fail(path, std::string("expected ") + what + ", got '" + node.Scalar() + "'");
    }
  }

  double Number(const YAML::Node& node, const std::string& path) const {
    const double v = Scalar<double>(node, path, "a number");
    if (!std::isfinite(v)) Fail(path, "expected a finite number");
    return v;
  }

  void Read(const YAML::Node& n, const std::string& path, double* v) const { *v = Number(n, path); }
  void Read(const YAML::Node& n, const std::string& path, int* v) const {
    *v = Scalar<int>(n, path, "an integer");
  }
  void Read(const YAML::Node& n, const std::string& path, unsigned* v) const {
    const long long x = Scalar<long long>(n, path, "a non-negative integer");
    if (x < 0) Fail(path, "expected a non-negative integer");
    *v = static_cast<unsigned>(x);
  }
  void Read(const YAML::Node& n, const std::string& path, std::size_t* v) const {
    const long long x = Scalar<long long>(n, path, "a non-negative integer");
    if (x < 0) Fail(path, "expected a non-negative integer");
    *v = static_cast<std::size_t>(x);
  }
  void Read(const YAML::Node& n, const std::string& path, bool* v) const {
    *v = Scalar<bool>(n, path, "true or false");
  }
  void Read(const YAML::Node& n, const std::string& path, std::string* v) const {
    *v = Scalar<std::string>(n, path, "a string");
  }
  void Read(const YAML::Node& n, const std::string& path, Eigen::Vector3d* v) const {
    if (!n.IsSequence() || n.size() != 3) Fail(path, "expected a list of 3 numbers");
    for (int i = 0; i < 3; ++i) (*v)[i] = Number(n[i], path + "[" + std::to_string(i) + "]");
  }
  void Read(const YAML::Node& n, const std::string& path, std::vector<double>* v) const {
    if (!n.IsSequence()) Fail(path, "expected a list of numbers");
    v->clear();
    for (std::size_t i = 0; i < n.size(); ++i) {
      v->push_back(Number(n[i], path + "[" + std::to_string(i) + "]"));
    }
  }

  std::string source_;
  std::vector<Level> stack_;
};

// Writes every parameter into a JSON object.
class JsonOut {
 public:
  explicit JsonOut(JsonWriter& j) : j_(j) {}
  template <class T>
  void operator()(const char* key, const T& v) {
    Write(key, v);
  }
  template <class F>
  void Group(const char* key, F&& body) {
    j_.BeginObject(key);
    body();
    j_.EndObject();
  }

 private:
  void Write(const char* key, double v) { j_.Value(key, v); }
  void Write(const char* key, int v) { j_.Value(key, v); }
  void Write(const char* key, unsigned v) { j_.Value(key, static_cast<long long>(v)); }
  void Write(const char* key, std::size_t v) { j_.Value(key, v); }
  void Write(const char* key, bool v) { j_.Value(key, v); }
  void Write(const char* key, const std::string& v) { j_.Value(key, v); }
  void Write(const char* key, const Eigen::Vector3d& v) { j_.Value(key, v); }
  void Write(const char* key, const std::vector<double>& v) {
    j_.BeginArray(key);
    for (double x : v) j_.Value(nullptr, x);
    j_.EndArray();
  }
  JsonWriter& j_;
};

// Writes every parameter as YAML.
class YamlOut {
 public:
  explicit YamlOut(YAML::Emitter& e) : e_(e) {}
  template <class T>
  void operator()(const char* key, const T& v) {
    e_ << YAML::Key << key << YAML::Value;
    Write(v);
  }
  template <class F>
  void Group(const char* key, F&& body) {
    e_ << YAML::Key << key << YAML::Value << YAML::BeginMap;
    body();
    e_ << YAML::EndMap;
  }

 private:
  template <class T>
  void Write(const T& v) {
    e_ << v;
  }
  // The shortest decimal that reads back as the same double.
  void Write(double v) {
    char buf[32];
    for (int precision = 15; precision <= 17; ++precision) {
      std::snprintf(buf, sizeof(buf), "%.*g", precision, v);
      if (std::strtod(buf, nullptr) == v) break;
    }
    e_ << std::string(buf);
  }
  void Write(const Eigen::Vector3d& v) {
    e_ << YAML::Flow << YAML::BeginSeq;
    for (int i = 0; i < 3; ++i) Write(v[i]);
    e_ << YAML::EndSeq;
  }
  void Write(const std::vector<double>& v) {
    e_ << YAML::Flow << YAML::BeginSeq;
    for (double x : v) Write(x);
    e_ << YAML::EndSeq;
  }
  YAML::Emitter& e_;
};

}  // namespace

Profile DefaultProfile() { return Profile{}; }

Profile ProfileFromYaml(const std::string& yaml, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(source + ": not YAML: " + e.what());
  }
  Profile p = DefaultProfile();
  if (root.IsNull()) {
    p.source = source;
    return p;  // an empty file overrides nothing
  }
  YamlReader reader(root, source);
  VisitProfile(reader, p);
  reader.Finish();
  p.source = source;
  return p;
}

Profile LoadProfile(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::invalid_argument(path + ": cannot read the parameter profile");
  std::stringstream text;
  text << f.rdbuf();
  return ProfileFromYaml(text.str(), path);
}

std::string ProfileYaml(const Profile& profile) {
  Profile p = profile;
  YAML::Emitter e;
  e << YAML::BeginMap;
  YamlOut out(e);
  VisitProfile(out, p);
  e << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

void WriteProfileJson(JsonWriter& j, const char* key, const Profile& profile) {
  Profile p = profile;
  j.BeginObject(key);
  j.Value("source", p.source.empty() ? "compiled defaults" : p.source);
  JsonOut out(j);
  VisitProfile(out, p);
  j.EndObject();
}

}  // namespace pickplace::executive
