// `softpinch view` on a folder that is not a run: one line, exit code 2, and what is wrong
// (the folder, or that this build has no viewer).
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "command_support.hpp"
#include "test_files.hpp"
#include "softpinch/app/view.hpp"

namespace softpinch::app {
namespace {

TEST(View, TheCommandSaysWhatIsWrongInOneLine) {
  const test::CommandResult r = test::run_command(std::string(SOFTPINCH_EXE) + " view /nonexistent/softpinch-run");
  const std::string& out = r.out;
  EXPECT_EQ(r.exit_code, 2) << out;
  EXPECT_EQ(out.rfind("softpinch: error: ", 0), 0u) << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
  if (viewer_available()) EXPECT_NE(out.find("/nonexistent/softpinch-run"), std::string::npos) << out;
  else EXPECT_NE(out.find("without the viewer"), std::string::npos) << out;
}

// The view draws from the summary's parameters: a length that no model has is refused, named.
TEST(View, ASummaryOfNoModelIsRefusedByName) {
  if (!viewer_available()) GTEST_SKIP() << "built without the viewer";
  const std::filesystem::path dir = test::fresh_path("negative");
  ASSERT_EQ(test::run_command(std::string(SOFTPINCH_EXE) + " simulate paper --t-end 0.01 --no-plot --quiet --out " +
                              dir.string()).exit_code, 0);
  std::string summary = test::read_file(dir / "summary.json");
  const size_t at = summary.find("\"l1\": ");
  ASSERT_NE(at, std::string::npos);
  summary.insert(at + 6, "-");
  std::ofstream(dir / "summary.json") << summary;
  const test::CommandResult r = test::run_command(std::string(SOFTPINCH_EXE) + " view " + dir.string());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_EQ(r.out.rfind("softpinch: error: ", 0), 0u) << r.out;
  EXPECT_NE(r.out.find("parameters: l1 = -"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "view.html"));
}

}  // namespace
}  // namespace softpinch::app
