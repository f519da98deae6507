// libFuzzer target: planning::pickplace::ParseGoal on arbitrary text. Expected failures are
// std::invalid_argument; anything else is a finding. A goal that parses must parse back from its
// fluents' names joined by "∧" to the same goal.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "fuzz/fuzz_util.h"
#include "planning/pickplace/goal_parser.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace pp = pickplace::planning::pickplace;
  const std::string text(reinterpret_cast<const char*>(data), size);
  pp::GoalParseOptions options;
  options.strict_in = size > 0 && (data[size - 1] & 1);
  pickplace::planning::hpn::Goal goal;
  try {
    goal = pp::ParseGoal(text, options);
  } catch (const std::invalid_argument& e) {
    pickplace::fuzz::ReportRejected(e);
    return 0;
  }
  if (options.strict_in) return 0;  // names then carry ", strict", which goals do not spell
  std::string written;
  for (const auto& fluent : goal.fluents()) {
    written += (written.empty() ? "" : " \xE2\x88\xA7 ") + fluent.Name();
  }
  try {
    if (pp::ParseGoal(written) != goal) {
      std::fprintf(stderr, "goal_fuzz: \"%s\" reads back as a different goal\n", written.c_str());
      std::abort();
    }
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "goal_fuzz: a parsed goal does not read back: %s\n", e.what());
    std::abort();
  }
  return 0;
}
