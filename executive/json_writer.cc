#include "executive/json_writer.h"

#include <cmath>
#include <cstdio>

namespace pickplace::executive {

std::string JsonWriter::Quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof(buf), "\\u%04x", c);
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

void JsonWriter::Key(const char* key) {
  if (!first_) out_ << ",";
  out_ << "\n" << std::string(2 * depth_, ' ');
  if (key) out_ << Quote(key) << ": ";
  first_ = false;
}

JsonWriter& JsonWriter::Open(const char* key, char bracket) {
  if (depth_ > 0 || !first_) Key(key);
  out_ << bracket;
  ++depth_;
  first_ = true;
  return *this;
}

JsonWriter& JsonWriter::Close(char bracket) {
  --depth_;
  if (!first_) out_ << "\n" << std::string(2 * depth_, ' ');
  out_ << bracket;
  first_ = false;
  return *this;
}

JsonWriter& JsonWriter::Value(const char* key, double v) {
  Key(key);
  if (!std::isfinite(v)) {
    out_ << "null";  // JSON has no NaN or infinity
  } else {
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%.6g", v);
    out_ << buf;
  }
  return *this;
}

JsonWriter& JsonWriter::Value(const char* key, const Eigen::Vector3d& v) {
  BeginArray(key);
  for (int i = 0; i < 3; ++i) Value(nullptr, v[i]);
  return EndArray();
}

}  // namespace pickplace::executive
