// core/parameters.h: the rules of each parameter type, and the renderings.
#include "avdet/core/parameters.h"

#include <gtest/gtest.h>

#include <cmath>

namespace avdet {
namespace {

struct Example {
  double ratio = 0.5;
  int size = 3;
  bool flag = true;
};

constexpr Parameter<Example> kTable[] = {
    {{"ratio", ParameterType::kReal, 0, 1, true, "", "a share"}, &Example::ratio},
    {{"size", ParameterType::kInteger, 1, 9, false, "pixels", "a kernel"}, &Example::size},
    {{"flag", ParameterType::kBoolean, 0, 1, false, "", "a switch"}, &Example::flag},
};

TEST(Parameters, EachTypeKeepsItsRules) {
  Example e;
  const std::vector<BoundParameter> p = Bind(std::span<const Parameter<Example>>(kTable), e);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(AssignParameter(p[0], 1), "");
  EXPECT_EQ(e.ratio, 1);
  EXPECT_EQ(AssignParameter(p[0], 0), "ratio: expected a number in (0, 1], found 0");
  EXPECT_EQ(AssignParameter(p[0], 1.0000001), "ratio: expected a number in (0, 1], found 1.0000001");
  EXPECT_NE(AssignParameter(p[0], std::nan("")), "");
  EXPECT_NE(AssignParameter(p[0], -HUGE_VAL), "");
  EXPECT_EQ(AssignParameter(p[1], 9), "");
  EXPECT_EQ(e.size, 9);
  EXPECT_EQ(AssignParameter(p[1], 8.5), "size: expected an integer in [1, 9], found 8.5");
  EXPECT_EQ(AssignParameter(p[1], 1e300), "size: expected an integer in [1, 9], found 1e+300");
  EXPECT_EQ(e.size, 9);  // unchanged by a refused value
  EXPECT_EQ(AssignParameter(p[2], 0), "");
  EXPECT_FALSE(e.flag);
  EXPECT_EQ(AssignParameter(p[2], 2), "flag: expected 0 or 1, found 2");
  EXPECT_EQ(CheckParameter(p[1]), "");
  e.size = 0;
  EXPECT_EQ(CheckParameter(p[1]), "size: expected an integer in [1, 9], found 0");
  EXPECT_EQ(FindParameter(p, "flag"), &p[2]);
  EXPECT_EQ(FindParameter(p, "nope"), nullptr);
  EXPECT_EQ(ParameterNames(p), "ratio, size, flag");
}

TEST(Parameters, TablesShowDefaultsAndRanges) {
  const Example defaults;
  const std::vector<BoundParameter> p = Bind(std::span<const Parameter<Example>>(kTable), defaults);
  EXPECT_EQ(ParameterTableMarkdown(p),
            "| parameter | default | range | unit | meaning |\n|---|---|---|---|---|\n"
            "| `ratio` | 0.5 | (0, 1] |  | a share |\n"
            "| `size` | 3 | integer [1, 9] | pixels | a kernel |\n"
            "| `flag` | 1 | 0 or 1 |  | a switch |\n");
  EXPECT_EQ(ParameterHelp(p),
            "  ratio=0.5             (0, 1]: a share\n"
            "  size=3                integer [1, 9] pixels: a kernel\n"
            "  flag=1                0 or 1: a switch\n");
}

}  // namespace
}  // namespace avdet
