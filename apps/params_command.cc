// pickplace params: the parameter profile, as YAML: the tuned defaults, or those with a file's
// overrides (checked as every command checks it).
#include <iostream>

#include "apps/cli.h"
#include "apps/commands.h"
#include "apps/profile_option.h"

namespace pickplace::apps {

int RunParams(const std::vector<std::string>& args) {
  ArgParser p("params",
              "Prints the parameter profile as YAML: every tuned parameter of perception, object\n"
              "identity, motion, the domain and HPN, with its value. With --params FILE, the\n"
              "defaults with FILE's overrides (unknown keys and values of the wrong type are\n"
              "errors). Save the output, keep the keys you change, and pass the file to run,\n"
              "trials, process, plan-motion, segment or live with --params.");
  AddProfileOption(p);
  p.Parse(args);
  if (p.help_requested()) {
    std::cout << p.Help();
    return 0;
  }
  const executive::Profile profile = ProfileOption(p);
  std::cout << "# pickplace parameter profile: "
            << (profile.source.empty() ? "the compiled defaults" : profile.source) << "\n"
            << executive::ProfileYaml(profile);
  return 0;
}

}  // namespace pickplace::apps
