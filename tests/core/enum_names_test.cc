// core/enum_names.h: one table gives both directions and the list.
#include "avdet/core/enum_names.h"

#include <gtest/gtest.h>

#include "avdet/metrics/protocol.h"

namespace avdet {
namespace {

enum class Colour { kRed, kGreen, kBlue };
constexpr EnumName<Colour> kColourNames[] = {{Colour::kRed, "red"}, {Colour::kGreen, "green"}};

TEST(EnumNames, BothDirectionsAndTheList) {
  static_assert(NameOf(kColourNames, Colour::kGreen) == "green");
  EXPECT_EQ(NameOf(kColourNames, Colour::kBlue), "");  // not in the table
  EXPECT_EQ(ValueOf(kColourNames, "red"), Colour::kRed);
  EXPECT_FALSE(ValueOf(kColourNames, "Red"));
  EXPECT_EQ(NamesOf(kColourNames), (std::vector<std::string_view>{"red", "green"}));
  // The library's tables round-trip every value.
  for (const Protocol p : {Protocol::kCoco, Protocol::kVoc, Protocol::kVoc11}) {
    EXPECT_EQ(ProtocolFromName(ProtocolName(p)), p);
  }
}

}  // namespace
}  // namespace avdet
