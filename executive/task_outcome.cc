#include "executive/task_outcome.h"

namespace pickplace::executive {

std::string ShortName(const std::string& primitive) {
  const std::string suffix = "Primitive";
  if (primitive.size() > suffix.size() &&
      primitive.compare(primitive.size() - suffix.size(), suffix.size(), suffix) == 0) {
    return primitive.substr(0, primitive.size() - suffix.size());
  }
  return primitive;
}

std::string Clip(const std::string& s, std::size_t n) {
  return s.size() <= n ? s : s.substr(0, n - 3) + "...";
}

std::string Describe(const PrimitiveRecord& r) {
  std::string s = ShortName(r.name) + "(";
  for (std::size_t i = 0; i < r.args.size(); ++i) s += (i ? ", " : "") + r.args[i];
  return s + ")";
}

}  // namespace pickplace::executive
