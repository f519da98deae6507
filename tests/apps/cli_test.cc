#include "apps/cli.h"

#include <gtest/gtest.h>

namespace pickplace::apps {
namespace {

ArgParser Parser() {
  ArgParser p("demo", "A demo command.");
  p.AddOption("scene", "FILE", "scene file", "default.yaml");
  p.AddOption("seed", "N", "seed", "1");
  p.AddOption("scale", "X", "scale");
  p.AddFlag("quiet", "say nothing");
  p.AddPositional("INPUT", "input", false);
  return p;
}

TEST(ArgParserTest, ParsesOptionsFlagsAndPositionals) {
  ArgParser p = Parser();
  p.Parse({"in.pcd", "--seed", "42", "--scale=2.5", "--quiet"});
  EXPECT_EQ(p.Get("INPUT"), "in.pcd");
  EXPECT_EQ(p.GetUint("seed"), 42u);
  EXPECT_DOUBLE_EQ(p.GetDouble("scale"), 2.5);
  EXPECT_TRUE(p.Flag("quiet"));
  EXPECT_EQ(p.Get("scene"), "default.yaml");
  EXPECT_FALSE(p.help_requested());
}

TEST(ArgParserTest, HelpListsEveryOptionWithDefaults) {
  ArgParser p = Parser();
  p.Parse({"--help"});
  EXPECT_TRUE(p.help_requested());
  const std::string h = p.Help();
  EXPECT_NE(h.find("usage: pickplace demo [INPUT] [options]"), std::string::npos);
  EXPECT_NE(h.find("--scene FILE"), std::string::npos);
  EXPECT_NE(h.find("(default: default.yaml)"), std::string::npos);
  EXPECT_NE(h.find("--quiet"), std::string::npos);
}

TEST(ArgParserTest, BadCommandLinesThrowUsageErrors) {
  const std::vector<std::vector<std::string>> bad = {
      {"--nope"}, {"-x"}, {"--seed"}, {"a", "b"}, {"--quiet=1"}};
  for (const auto& args : bad) {
    ArgParser p = Parser();
    EXPECT_THROW(p.Parse(args), UsageError) << args[0];
  }
  ArgParser p = Parser();
  p.Parse({"--seed", "-3", "--scale", "abc"});
  EXPECT_THROW(p.GetUint("seed"), UsageError);
  EXPECT_THROW(p.GetDouble("scale"), UsageError);
  ArgParser required("r", "needs a file");
  required.AddPositional("FILE", "file", true);
  EXPECT_THROW(required.Parse({}), UsageError);
  ArgParser no_default = Parser();
  no_default.Parse({});
  EXPECT_THROW(no_default.Get("scale"), UsageError);
}

}  // namespace
}  // namespace pickplace::apps
