// Trajectory CSV (io/trajectory_csv.hpp): rows with non-finite numbers are counted, with
// their columns and first time, and written in one spelling.
#include <filesystem>
#include <limits>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "command_support.hpp"
#include "test_files.hpp"
#include "softpinch/io/output_file.hpp"
#include "softpinch/io/trajectory_csv.hpp"

namespace {

namespace fs = std::filesystem;
using namespace softpinch::test;
using namespace softpinch::io;

TEST(NonFinite, TrajectoryRowsAreCounted) {
  const fs::path dir = fresh_dir("csv");
  OutputSet set;
  AtomicFile& f = set.add(dir / "trajectory.csv");
  TrajectoryWriter w(f);
  softpinch::Observables o{};
  w.write(0.0, o);
  o.energy = std::numeric_limits<double>::infinity();
  o.f1 = -std::numeric_limits<double>::quiet_NaN();
  w.write(0.5, o);
  set.commit();
  EXPECT_EQ(w.rows(), 2);
  EXPECT_EQ(w.non_finite_rows(), 1);
  EXPECT_EQ(w.first_non_finite_t(), 0.5);
  EXPECT_EQ(w.non_finite_columns(), (std::set<std::string>{"E", "f1"}));
  const std::string text = read_file(dir / "trajectory.csv");
  EXPECT_NE(text.find(",inf,"), std::string::npos);
  EXPECT_EQ(text.find("-nan"), std::string::npos);  // one spelling: nan
}

}  // namespace
