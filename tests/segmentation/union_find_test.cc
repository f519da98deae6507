#include "segmentation/union_find.h"

#include <random>

#include <gtest/gtest.h>

namespace pickplace::segmentation {
namespace {

TEST(UnionFindTest, JoinsSetsAndCountsTheirSizes) {
  UnionFind sets(6);
  EXPECT_EQ(sets.size(), 6u);
  EXPECT_NE(sets.Find(0), sets.Find(1));
  sets.Unite(0, 1);
  sets.Unite(2, 3);
  sets.Unite(1, 3);
  EXPECT_EQ(sets.Find(0), sets.Find(2));
  EXPECT_EQ(sets.SizeOf(3), 4u);
  EXPECT_EQ(sets.SizeOf(4), 1u);
  EXPECT_EQ(sets.Unite(0, 3), sets.Find(1));  // already joined: returns the root
  EXPECT_NE(sets.Find(4), sets.Find(5));
}

TEST(UnionFindTest, AgreesWithALabelPropagationReference) {
  const std::uint32_t n = 300;
  std::mt19937 rng(1);
  UnionFind sets(n);
  std::vector<std::uint32_t> label(n);
  for (std::uint32_t i = 0; i < n; ++i) label[i] = i;
  for (int k = 0; k < 200; ++k) {
    const std::uint32_t a = rng() % n, b = rng() % n;
    sets.Unite(a, b);
    const std::uint32_t from = label[b], to = label[a];
    for (auto& l : label) {
      if (l == from) l = to;
    }
  }
  for (std::uint32_t i = 0; i < n; ++i) {
    for (std::uint32_t j = i + 1; j < n; j += 7) {
      EXPECT_EQ(sets.Find(i) == sets.Find(j), label[i] == label[j]);
    }
  }
}

}  // namespace
}  // namespace pickplace::segmentation
