#include "apps/profile_option.h"

#include <stdexcept>

namespace pickplace::apps {

void AddProfileOption(ArgParser& p) {
  p.AddOption("params", "FILE",
              "parameter profile (YAML) overriding the tuned defaults; 'pickplace params' prints "
              "them all (docs/parameters.md)");
}

executive::Profile ProfileOption(const ArgParser& p) {
  if (!p.Has("params")) return executive::DefaultProfile();
  try {
    return executive::LoadProfile(p.Get("params"));
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--params: ") + e.what());
  }
}

}  // namespace pickplace::apps
