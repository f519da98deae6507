#include "executive/json_writer.h"

#include <cmath>

#include <gtest/gtest.h>

namespace pickplace::executive {
namespace {

TEST(JsonWriterTest, NestsObjectsAndArraysWithCommasAndIndentation) {
  JsonWriter j;
  j.BeginObject();
  j.Value("name", "swap");
  j.Value("count", 2);
  j.Value("ok", true);
  j.BeginArray("list");
  j.Value(nullptr, 1.5);
  j.Value(nullptr, Eigen::Vector3d(1, 2, 3));
  j.EndArray();
  j.BeginObject("empty");
  j.EndObject();
  j.EndObject();
  EXPECT_EQ(j.str(),
            "{\n  \"name\": \"swap\",\n  \"count\": 2,\n  \"ok\": true,\n  \"list\": [\n    1.5,\n"
            "    [\n      1,\n      2,\n      3\n    ]\n  ],\n  \"empty\": {}\n}\n");
}

TEST(JsonWriterTest, QuotesStringsAndWritesNonFiniteNumbersAsNull) {
  EXPECT_EQ(JsonWriter::Quote("a\"b\\c\nd\te\x01"), "\"a\\\"b\\\\c\\nd\\te\\u0001\"");
  JsonWriter j;
  j.BeginObject();
  j.Value("nan", std::nan(""));
  j.Value("inf", INFINITY);
  j.EndObject();
  EXPECT_EQ(j.str(), "{\n  \"nan\": null,\n  \"inf\": null\n}\n");
}

}  // namespace
}  // namespace pickplace::executive
