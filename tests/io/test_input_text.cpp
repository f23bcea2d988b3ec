// Input text (io/input_text.hpp): the one number grammar of every input, values shown short
// and on one line in messages, and the closest name for a misspelt one.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "softpinch/io/input_text.hpp"

namespace {

using namespace softpinch::io;

TEST(InputText, OneNumberGrammar) {
  EXPECT_EQ(parse_number("3e5"), 3e5);
  EXPECT_EQ(parse_number("+1.5e-3"), 1.5e-3);
  EXPECT_EQ(parse_number("-0.5"), -0.5);
  EXPECT_EQ(parse_number(".5"), 0.5);
  EXPECT_TRUE(std::isinf(*parse_number("inf")));  // read, so that the caller can say "not finite"
  for (const char* bad : {"", " 1", "1 ", "0x1p3", "1_000", "1,5", "++1", "+-1", "1e", "e5", "5s", "1e400"})
    EXPECT_FALSE(parse_number(bad).has_value()) << bad;
  EXPECT_EQ(parse_count("25"), 25);
  EXPECT_EQ(parse_count("1e6"), 1000000);
  EXPECT_FALSE(parse_count("2.5").has_value());
  EXPECT_FALSE(parse_count("1e30").has_value());
}

TEST(InputText, ShownValuesAreShortAndOnOneLine) {
  EXPECT_EQ(shown("k1"), "k1");
  const std::string s = shown(std::string(300, 'a'));
  EXPECT_LT(s.size(), 90u);
  EXPECT_NE(s.find("(300 characters)"), std::string::npos) << s;
  EXPECT_EQ(shown("a\nb"), "a\\nb");
  EXPECT_EQ(shown(std::string(59, 'a') + "\xc3\xa9" + "zz", 60), std::string(59, 'a') + "... (63 characters)");
}

TEST(InputText, ClosestName) {
  const std::vector<std::string> names = {"simulate", "stability", "equilibrium", "parameters", "desired-compression"};
  EXPECT_EQ(closest("simulat", names), "simulate");
  EXPECT_EQ(closest("stabilty", names), "stability");
  EXPECT_EQ(closest("equilbrium", names), "equilibrium");
  EXPECT_EQ(closest("desired", names), "desired-compression");
  EXPECT_EQ(closest("zzz", names), "");
}

}  // namespace
