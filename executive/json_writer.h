#pragma once

#include <sstream>
#include <string>

#include <Eigen/Core>

namespace pickplace::executive {

/// A minimal streaming JSON writer for reports: objects, arrays, strings, numbers, booleans.
/// Commas and quoting are handled; nesting is the caller's (Begin/End pairs).
class JsonWriter {
 public:
  JsonWriter& BeginObject(const char* key = nullptr) { return Open(key, '{'); }
  JsonWriter& EndObject() { return Close('}'); }
  JsonWriter& BeginArray(const char* key = nullptr) { return Open(key, '['); }
  JsonWriter& EndArray() { return Close(']'); }
  JsonWriter& Value(const char* key, const std::string& v) {
    Key(key);
    out_ << Quote(v);
    return *this;
  }
  JsonWriter& Value(const char* key, const char* v) { return Value(key, std::string(v)); }
  JsonWriter& Value(const char* key, double v);
  JsonWriter& Value(const char* key, int v) { return Value(key, static_cast<long long>(v)); }
  JsonWriter& Value(const char* key, long long v) {
    Key(key);
    out_ << v;
    return *this;
  }
  JsonWriter& Value(const char* key, std::size_t v) {
    Key(key);
    out_ << v;
    return *this;
  }
  JsonWriter& Value(const char* key, bool v) {
    Key(key);
    out_ << (v ? "true" : "false");
    return *this;
  }
  JsonWriter& Value(const char* key, const Eigen::Vector3d& v);
  std::string str() const { return out_.str() + "\n"; }

  static std::string Quote(const std::string& s);

 private:
  JsonWriter& Open(const char* key, char bracket);
  JsonWriter& Close(char bracket);
  void Key(const char* key);
  std::ostringstream out_;
  bool first_ = true;
  int depth_ = 0;
};

}  // namespace pickplace::executive
