#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace pickplace::apps {

/// A command line the user must fix: unknown option, missing value, bad number. Exit status 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A small declarative parser for one subcommand: `--name VALUE`, `--name=VALUE`, `--flag`, and
/// positionals, with generated --help text.
class ArgParser {
 public:
  ArgParser(std::string command, std::string summary);

  /// An option taking a value; `default_value` empty means none.
  void AddOption(const std::string& name, const std::string& value_name, const std::string& help,
                 const std::string& default_value = "");
  void AddFlag(const std::string& name, const std::string& help);
  void AddPositional(const std::string& name, const std::string& help, bool required);

  /// Parses the arguments after the subcommand. Throws UsageError. `--help`/`-h` stops parsing
  /// and sets help_requested().
  void Parse(const std::vector<std::string>& args);

  bool help_requested() const { return help_; }
  std::string Help() const;

  bool Has(const std::string& name) const;
  /// The value given or the default; throws UsageError when neither exists.
  std::string Get(const std::string& name) const;
  /// The value as a number; throws UsageError naming the option when it is not one.
  double GetDouble(const std::string& name) const;
  std::uint64_t GetUint(const std::string& name) const;
  bool Flag(const std::string& name) const;

 private:
  struct Option {
    std::string value_name;  // empty for flags
    std::string help;
    std::string default_value;
  };
  struct Positional {
    std::string name;
    std::string help;
    bool required;
  };
  std::string command_;
  std::string summary_;
  std::map<std::string, Option> options_;
  std::vector<std::string> option_order_;
  std::vector<Positional> positionals_;
  std::map<std::string, std::string> values_;
  bool help_ = false;
};

}  // namespace pickplace::apps
