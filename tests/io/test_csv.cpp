// The CSV reader (io/csv.hpp): plain, empty and quoted fields (commas and doubled quotes
// inside), and a whole file's header and rows, short rows padded and blank lines skipped.
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <sys/stat.h>

#include <gtest/gtest.h>

#include "test_files.hpp"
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

// A file read back is absent or regular: a FIFO (which would block the open) or a folder is
// refused, named; a link to a regular file is followed.
TEST(Csv, AFileReadBackThatIsAFifoOrAFolderIsRefused) {
  using softpinch::io::special_file_refusal;
  const std::filesystem::path dir = softpinch::test::fresh_dir("special");
  EXPECT_FALSE(special_file_refusal(dir / "absent.csv"));
  std::ofstream(dir / "plain.csv") << "x\n";
  EXPECT_FALSE(special_file_refusal(dir / "plain.csv"));
  std::filesystem::create_symlink(dir / "plain.csv", dir / "link.csv");
  EXPECT_FALSE(special_file_refusal(dir / "link.csv"));
  ASSERT_EQ(::mkfifo((dir / "fifo.csv").c_str(), 0600), 0);
  EXPECT_EQ(special_file_refusal(dir / "fifo.csv").value_or(""),
            (dir / "fifo.csv").string() + " is not a regular file (a FIFO, a device or a socket)");
  EXPECT_EQ(special_file_refusal(dir).value_or(""), dir.string() + " is a folder");
}

}  // namespace
