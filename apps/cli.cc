#include "apps/cli.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace pickplace::apps {

ArgParser::ArgParser(std::string command, std::string summary)
    : command_(std::move(command)), summary_(std::move(summary)) {}

void ArgParser::AddOption(const std::string& name, const std::string& value_name,
                          const std::string& help, const std::string& default_value) {
  options_[name] = Option{value_name, help, default_value};
  option_order_.push_back(name);
}

void ArgParser::AddFlag(const std::string& name, const std::string& help) {
  options_[name] = Option{"", help, ""};
  option_order_.push_back(name);
}

void ArgParser::AddPositional(const std::string& name, const std::string& help, bool required) {
  positionals_.push_back({name, help, required});
}

void ArgParser::Parse(const std::vector<std::string>& args) {
  std::size_t next_positional = 0;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--help" || a == "-h") {
      help_ = true;
      return;
    }
    if (a.rfind("--", 0) == 0 && a.size() > 2) {
      std::string name = a.substr(2);
      std::optional<std::string> inline_value;
      if (const auto eq = name.find('='); eq != std::string::npos) {
        inline_value = name.substr(eq + 1);
        name = name.substr(0, eq);
      }
      const auto it = options_.find(name);
      if (it == options_.end()) {
        throw UsageError("unknown option '--" + name + "' (see 'pickplace " + command_ +
                         " --help')");
      }
      if (it->second.value_name.empty()) {
        if (inline_value) throw UsageError("option '--" + name + "' takes no value");
        values_[name] = "1";
      } else if (inline_value) {
        values_[name] = *inline_value;
      } else {
        if (i + 1 >= args.size()) {
          throw UsageError("option '--" + name + "' needs a value (" + it->second.value_name + ")");
        }
        values_[name] = args[++i];
      }
      continue;
    }
    if (a.size() > 1 && a[0] == '-' && !(std::isdigit(static_cast<unsigned char>(a[1])))) {
      throw UsageError("unknown option '" + a + "' (see 'pickplace " + command_ + " --help')");
    }
    if (next_positional >= positionals_.size()) {
      throw UsageError("unexpected argument '" + a + "' (see 'pickplace " + command_ + " --help')");
    }
    values_[positionals_[next_positional++].name] = a;
  }
  for (std::size_t k = next_positional; k < positionals_.size(); ++k) {
    if (positionals_[k].required) {
      throw UsageError("missing " + positionals_[k].name + " (see 'pickplace " + command_ +
                       " --help')");
    }
  }
}

std::string ArgParser::Help() const {
  std::ostringstream s;
  s << "usage: pickplace " << command_;
  for (const auto& p : positionals_)
    s << (p.required ? " " : " [") << p.name << (p.required ? "" : "]");
  if (!option_order_.empty()) s << " [options]";
  s << "\n\n" << summary_ << "\n";
  if (!positionals_.empty()) {
    s << "\narguments:\n";
    for (const auto& p : positionals_) s << "  " << p.name << "\n      " << p.help << "\n";
  }
  s << "\noptions:\n";
  for (const auto& name : option_order_) {
    const Option& o = options_.at(name);
    s << "  --" << name;
    if (!o.value_name.empty()) s << " " << o.value_name;
    s << "\n      " << o.help;
    if (!o.default_value.empty()) s << " (default: " << o.default_value << ")";
    s << "\n";
  }
  s << "  --help\n      show this help\n";
  return s.str();
}

bool ArgParser::Has(const std::string& name) const { return values_.count(name) > 0; }

std::string ArgParser::Get(const std::string& name) const {
  if (const auto it = values_.find(name); it != values_.end()) return it->second;
  if (const auto it = options_.find(name);
      it != options_.end() && !it->second.default_value.empty()) {
    return it->second.default_value;
  }
  throw UsageError("missing --" + name + " (see 'pickplace " + command_ + " --help')");
}

double ArgParser::GetDouble(const std::string& name) const {
  const std::string v = Get(name);
  char* end = nullptr;
  errno = 0;
  const double d = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0' || errno != 0 || !std::isfinite(d)) {
    throw UsageError("--" + name + ": expected a number, got '" + v + "'");
  }
  return d;
}

std::uint64_t ArgParser::GetUint(const std::string& name) const {
  const std::string v = Get(name);
  char* end = nullptr;
  errno = 0;
  const unsigned long long u = std::strtoull(v.c_str(), &end, 10);
  if (v.empty() || v[0] == '-' || *end != '\0' || errno != 0) {
    throw UsageError("--" + name + ": expected a non-negative integer, got '" + v + "'");
  }
  return u;
}

bool ArgParser::Flag(const std::string& name) const { return values_.count(name) > 0; }

}  // namespace pickplace::apps
