#pragma once

// The --params FILE option every command that perceives or plans takes: the parameter profile
// (executive/profile.h), its compiled defaults overridden by the file.

#include "apps/cli.h"
#include "executive/profile.h"

namespace pickplace::apps {

/// Adds `--params FILE` to `p`.
void AddProfileOption(ArgParser& p);

/// The profile `p` asks for: the compiled defaults, with the overrides of --params FILE when
/// given. Throws UsageError naming the file, the key and what was expected for a bad file.
executive::Profile ProfileOption(const ArgParser& p);

}  // namespace pickplace::apps
