// The readers' text helpers: trimming, splitting, upper case, strict numbers.
#include "io/text_util.h"

#include <cmath>

#include <gtest/gtest.h>

namespace uniat::io {
namespace {

TEST(TextUtil, TrimSplitUpper) {
  EXPECT_EQ(Trim(" \t a b \r\n"), "a b");
  EXPECT_EQ(Trim("   "), "");
  EXPECT_EQ(Split("  1  2\t3\n"), (std::vector<std::string>{"1", "2", "3"}));
  EXPECT_TRUE(Split(" \n ").empty());
  EXPECT_EQ(Upper("lineOffset"), "LINEOFFSET");
}

TEST(TextUtil, TryNumberTakesWholeNumbersOnly) {
  double v = 0.0;
  EXPECT_TRUE(TryNumber("-1.5e3", &v));
  EXPECT_EQ(v, -1500.0);
  EXPECT_FALSE(TryNumber("", &v));
  EXPECT_FALSE(TryNumber("1.5 m", &v));
  EXPECT_FALSE(TryNumber("1e999", &v));  // overflow: ERANGE
  EXPECT_TRUE(TryNumber("inf", &v));     // callers that need finite values check
  EXPECT_TRUE(std::isinf(v));
}

}  // namespace
}  // namespace uniat::io
