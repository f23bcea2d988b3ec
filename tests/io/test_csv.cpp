// The CSV reader (io/csv.hpp): plain, empty and quoted fields (commas and doubled quotes
// inside), and a whole file's header and rows, short rows padded and blank lines skipped.
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "softpinch/io/csv.hpp"

namespace {

using softpinch::io::parse_csv;
using softpinch::io::split_csv_line;
using Fields = std::vector<std::string>;

TEST(Csv, SplitsPlainEmptyAndQuotedFields) {
  EXPECT_EQ(split_csv_line("a,1.5,,nan"), (Fields{"a", "1.5", "", "nan"}));
  EXPECT_EQ(split_csv_line(""), (Fields{""}));
  EXPECT_EQ(split_csv_line(","), (Fields{"", ""}));
  EXPECT_EQ(split_csv_line(R"(3,"held, then lost","say ""why""",x)"),
            (Fields{"3", "held, then lost", R"(say "why")", "x"}));
  EXPECT_EQ(split_csv_line(R"("")"), (Fields{""}));
}

TEST(Csv, ParsesAFileIntoItsHeaderAndRows) {
  const auto t = parse_csv("sample,status,note\n0,held,\n\n1,off_face,\"a, b\"\n2,held\n");
  EXPECT_EQ(t.names, (Fields{"sample", "status", "note"}));
  ASSERT_EQ(t.rows.size(), 3u);
  EXPECT_EQ(t.rows[1], (Fields{"1", "off_face", "a, b"}));
  EXPECT_EQ(t.rows[2], (Fields{"2", "held", ""}));  // padded to the header
  EXPECT_TRUE(parse_csv("").names.empty());
  EXPECT_EQ(parse_csv("x,y").rows.size(), 0u);  // a header without a line end
}

}  // namespace
