// Numbers in messages: the shortest text that reads back, written as a person writes it.
#include "io/number_text.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <limits>

namespace {
using anpc::io::number_text;

TEST(NumberText, WritesWholeNumbersOutAndLargeOrSmallOnesWithAShortExponent) {
  EXPECT_EQ(number_text(10), "10");
  EXPECT_EQ(number_text(-20), "-20");
  EXPECT_EQ(number_text(100000), "100000");
  EXPECT_EQ(number_text(1e6), "1e6");
  EXPECT_EQ(number_text(2.5e6), "2.5e6");
  EXPECT_EQ(number_text(0.5), "0.5");
  EXPECT_EQ(number_text(1e-4), "0.0001");
  EXPECT_EQ(number_text(5e-5), "5e-5");
  EXPECT_EQ(number_text(1e-12), "1e-12");
  EXPECT_EQ(number_text(std::numeric_limits<double>::infinity()), "inf");
}

TEST(NumberText, ReadsBackExactly) {
  for (const double v : {0.1, 1.0 / 3.0, 123456.789, 1e300, -7e-310, 1e5 + 0.5}) {
    EXPECT_EQ(std::strtod(number_text(v).c_str(), nullptr), v) << number_text(v);
  }
}
}  // namespace
