#include "planning/pickplace/goal_parser.h"

#include <algorithm>
#include <cctype>
#include <set>
#include <stdexcept>

#include "planning/pickplace/fluents.h"

namespace pickplace::planning::pickplace {
namespace {

constexpr char kAnd[] = "\xE2\x88\xA7";  // ∧
constexpr char kNot[] = "\xC2\xAC";      // ¬

bool IsNameChar(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
}

class Parser {
 public:
  Parser(const std::string& text, GoalParseOptions options) : text_(text), options_(options) {}

  std::vector<hpn::Fluent> Parse() {
    std::vector<hpn::Fluent> out;
    SkipSpace();
    if (AtEnd()) Fail("expected a fluent, the goal is empty");
    while (true) {
      out.push_back(ParseFluent());
      SkipSpace();
      if (AtEnd()) break;
      if (!ParseAnd()) Fail("expected '∧', '&' or 'and' between fluents");
      SkipSpace();
      if (AtEnd()) Fail("expected a fluent after the conjunction");
    }
    return out;
  }

 private:
  [[noreturn]] void Fail(const std::string& what) const { FailAt(what, pos_); }

  [[noreturn]] void FailAt(const std::string& what, std::size_t pos) const {
    // Characters, not bytes: UTF-8 continuation bytes do not count.
    std::size_t column = 1;
    for (std::size_t i = 0; i < pos && i < text_.size(); ++i) {
      if ((static_cast<unsigned char>(text_[i]) & 0xC0) != 0x80) ++column;
    }
    throw std::invalid_argument("goal \"" + text_ + "\": " + what + " at character " +
                                std::to_string(column));
  }

  bool AtEnd() const { return pos_ >= text_.size(); }
  void SkipSpace() {
    while (!AtEnd() && std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
  }
  bool Literal(const std::string& s) {
    if (text_.compare(pos_, s.size(), s) != 0) return false;
    pos_ += s.size();
    return true;
  }
  // A keyword: the word, then no name character.
  bool Keyword(const std::string& word) {
    if (pos_ + word.size() > text_.size()) return false;
    for (std::size_t i = 0; i < word.size(); ++i) {
      if (std::tolower(static_cast<unsigned char>(text_[pos_ + i])) != word[i]) return false;
    }
    if (pos_ + word.size() < text_.size() && IsNameChar(text_[pos_ + word.size()])) return false;
    pos_ += word.size();
    return true;
  }
  bool ParseAnd() { return Literal(kAnd) || Literal("&&") || Literal("&") || Keyword("and"); }

  std::string Name(const std::string& what) {
    SkipSpace();
    const std::size_t start = pos_;
    while (!AtEnd() && IsNameChar(text_[pos_])) ++pos_;
    if (pos_ == start) Fail("expected " + what);
    return text_.substr(start, pos_ - start);
  }
  void Expect(char c, const std::string& context) {
    SkipSpace();
    if (AtEnd() || text_[pos_] != c) {
      Fail("expected '" + std::string(1, c) + "'" + context +
           (AtEnd() ? ", found the end" : ", found '" + std::string(1, text_[pos_]) + "'"));
    }
    ++pos_;
  }
  bool Peek(char c) {
    SkipSpace();
    return !AtEnd() && text_[pos_] == c;
  }

  std::vector<std::string> Args(const std::string& fluent, std::size_t arity) {
    Expect('(', " after " + fluent);
    std::vector<std::string> args;
    for (std::size_t i = 0; i < arity; ++i) {
      if (i > 0) Expect(',', " between the arguments of " + fluent);
      args.push_back(Name(i == 0 ? "an object name" : "a region name"));
    }
    if (Peek(',')) Fail(fluent + " takes " + std::to_string(arity) + " argument(s)");
    Expect(')', " to close " + fluent);
    return args;
  }

  hpn::Fluent ParseFluent() {
    bool negated = false;
    const std::size_t start = pos_;
    if (Literal(kNot) || Literal("!") || Keyword("not")) {
      negated = true;
      SkipSpace();
    }
    const std::size_t name_pos = pos_;
    const std::string name = Name("a fluent name");
    hpn::Fluent fluent = ScannedTable();
    if (name == "ScannedTable") {
      if (Peek('(')) {
        ++pos_;
        Expect(')', ": ScannedTable takes no arguments");
      }
      fluent = ScannedTable();
    } else if (name == "LookingAt") {
      fluent = LookingAt(Args(name, 1)[0]);
    } else if (name == "LookedAt") {
      fluent = LookedAt(Args(name, 1)[0]);
    } else if (name == "In") {
      const auto a = Args(name, 2);
      fluent = In(a[0], a[1], options_.strict_in);
    } else if (name == "KIn") {
      const auto a = Args(name, 2);
      fluent = KIn(a[0], a[1], options_.strict_in);
    } else if (name == "Holding") {
      std::string object = Args(name, 1)[0];
      if (object == "nothing" || object == "Nothing") object = kNothing;
      fluent = Holding(object);
    } else if (name == "Overlaps") {
      const auto a = Args(name, 2);
      fluent = Overlaps(a[0], a[1]);
    } else if (name == "ClearX") {
      Expect('(', " after ClearX");
      const std::string region = Name("a region name");
      std::set<std::string> exceptions;
      if (Peek(',')) {
        ++pos_;
        Expect('{', " around ClearX's exceptions");
        if (!Peek('}')) {
          exceptions.insert(Name("an object name"));
          while (Peek(',')) {
            ++pos_;
            exceptions.insert(Name("an object name"));
          }
        }
        Expect('}', " to close ClearX's exceptions");
      }
      Expect(')', " to close ClearX");
      fluent = ClearX(region, exceptions);
    } else {
      FailAt("unknown fluent '" + name +
                 "' (known: ScannedTable, LookingAt, LookedAt, In, KIn, Holding, ClearX, Overlaps)",
             name_pos);
    }
    if (negated) {
      if (fluent.As<OverlapsFluent>() == nullptr) {
        FailAt("only Overlaps can be negated in a goal", start);
      }
      fluent = hpn::Not(fluent);
    }
    return fluent;
  }

  const std::string& text_;
  GoalParseOptions options_;
  std::size_t pos_ = 0;
};

}  // namespace

std::vector<hpn::Fluent> ParseGoalFluents(const std::string& text, GoalParseOptions options) {
  return Parser(text, options).Parse();
}

hpn::Goal ParseGoal(const std::string& text, GoalParseOptions options) {
  return hpn::Goal(ParseGoalFluents(text, options));
}

void ValidateGoal(const hpn::Goal& goal, const PickPlaceWorld& world) {
  const std::string held = world.robot().arm.held ? world.robot().arm.held->id : std::string();
  for (const hpn::Fluent& fluent : goal.fluents()) {
    const std::string object = ObjectOf(fluent);
    if (!object.empty() && object != held && world.model().FindObject(object) == nullptr) {
      std::string known;
      for (const auto& o : world.model().objects) known += (known.empty() ? "" : ", ") + o.id;
      throw std::invalid_argument("goal fluent " + fluent.Name() + ": no object '" + object +
                                  "' in the world (known: " + known + ")");
    }
    if (const Zone* zone = ZoneOf(fluent)) {
      if (!zone->is_motion() && !zone->is_carried() && world.FindRegion(zone->name()) == nullptr) {
        std::string known;
        for (const auto& r : world.regions()) known += (known.empty() ? "" : ", ") + r.name;
        throw std::invalid_argument("goal fluent " + fluent.Name() + ": no region '" +
                                    zone->name() + "' in the world (known: " + known + ")");
      }
    }
  }
}

const char* GoalOrderName(GoalOrder order) {
  switch (order) {
    case GoalOrder::kAsWritten:
      return "as-written";
    case GoalOrder::kReversed:
      return "reversed";
  }
  return "unknown";
}

std::vector<std::string> PlacementOrder(const std::vector<hpn::Fluent>& fluents, GoalOrder order) {
  std::vector<std::string> out;
  for (const hpn::Fluent& f : fluents) {
    std::string object;
    if (const auto* in = f.As<InFluent>()) object = in->object();
    if (const auto* kin = f.As<KInFluent>()) object = kin->object();
    if (!object.empty() && std::find(out.begin(), out.end(), object) == out.end()) {
      out.push_back(object);
    }
  }
  if (order == GoalOrder::kReversed) std::reverse(out.begin(), out.end());
  return out;
}

}  // namespace pickplace::planning::pickplace
