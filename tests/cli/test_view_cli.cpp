// `softpinch view` on a folder that is not a run: one line, exit code 2, and what is wrong
// (the folder, or that this build has no viewer).
#include <algorithm>
#include <string>

#include <gtest/gtest.h>

#include "command_support.hpp"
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

}  // namespace
}  // namespace softpinch::app
