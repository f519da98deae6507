#include "worldmodel/scene_yaml_text.h"

#include <algorithm>
#include <charconv>
#include <cmath>

namespace pickplace::worldmodel::scene_yaml {
namespace {

// Longest "got ..." excerpt quoted in a message.
constexpr std::size_t kMaxExcerpt = 80;

}  // namespace

std::string Join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

std::string Index(const std::string& path, std::size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

std::string FormatNumber(double x, int significant_digits) {
  if (std::isnan(x)) return ".nan";
  if (std::isinf(x)) return x > 0 ? ".inf" : "-.inf";
  if (x == 0.0) x = 0.0;  // no "-0"
  char buf[64];
  const auto result =
      significant_digits > 0
          ? std::to_chars(buf, buf + sizeof(buf), x, std::chars_format::general, significant_digits)
          : std::to_chars(buf, buf + sizeof(buf), x);
  return std::string(buf, result.ptr);
}

std::string FormatMillimetres(double metres) {
  char buf[64];
  const auto result =
      std::to_chars(buf, buf + sizeof(buf), metres * 1000.0, std::chars_format::fixed, 1);
  return std::string(buf, result.ptr) + " mm";
}

std::string FormatVector(const Eigen::Vector3d& v) {
  return "[" + FormatNumber(v.x()) + ", " + FormatNumber(v.y()) + ", " + FormatNumber(v.z()) + "]";
}

std::string MarkSuffix(const YAML::Mark& mark) {
  if (mark.line < 0) return "";
  return " (line " + std::to_string(mark.line + 1) + ", column " + std::to_string(mark.column + 1) +
         ")";
}

std::string Excerpt(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "nothing";
  std::string text;
  if (node.IsScalar()) {
    text = node.Tag() == "!" ? "\"" + node.Scalar() + "\"" : node.Scalar();
  } else {
    YAML::Emitter emitter;
    emitter.SetSeqFormat(YAML::Flow);
    emitter.SetMapFormat(YAML::Flow);
    emitter << node;
    text = emitter.c_str();
  }
  std::replace(text.begin(), text.end(), '\n', ' ');
  if (text.size() > kMaxExcerpt) text = text.substr(0, kMaxExcerpt - 3) + "...";
  return text;
}

std::string JoinKeys(const std::vector<std::string>& keys) {
  std::string out;
  for (const auto& k : keys) out += (out.empty() ? "" : ", ") + k;
  return out;
}

}  // namespace pickplace::worldmodel::scene_yaml
