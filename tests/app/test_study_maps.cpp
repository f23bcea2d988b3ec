// The study maps (app/study_maps.hpp): the map table, the gnuplot scripts and, with gnuplot,
// the pictures of a small study, with nothing half-written left behind.
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <gtest/gtest.h>

#include "study_files.hpp"
#include "test_files.hpp"
#include "softpinch/app/study_maps.hpp"
#include "softpinch/studies/study_design.hpp"
#include "softpinch/studies/study_map_data.hpp"
#include "softpinch/studies/study_run.hpp"

namespace {

namespace fs = std::filesystem;
using namespace softpinch::studies;
using namespace softpinch::app;
using namespace softpinch::test;

TEST(StudyMaps, WritesTheMapTablesAndScripts) {
  const StudyDesign d = load_study(write_study("small", kSmallStudy).string());
  StudyRunOptions o{fresh_dir("maps")};
  o.threads = 2;
  run_study(d, o);
  const StudyMaps maps = write_study_maps(d, o.dir, true);
  for (const char* f : {"map.csv", "map.gp", "basin.gp", "scatter.gp"}) EXPECT_TRUE(fs::exists(o.dir / f)) << f;
  if (maps.message.empty()) {  // gnuplot is there: every picture drawn, complete
    EXPECT_EQ(maps.images.size(), 3u);
    for (const auto& png : maps.images) EXPECT_GT(fs::file_size(png), 1000u) << png;
  }
  std::ifstream in(o.dir / "map.csv");
  std::string header, line;
  std::getline(in, header);
  EXPECT_EQ(header.rfind("grid_point,i0,i1,c_phi,spin_rate0,samples,spin_rms_final_mean,held_fraction", 0), 0u)
      << header;
  int rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, 4);
  for (const auto& f : fs::directory_iterator(o.dir))
    EXPECT_NE(f.path().extension(), ".partial") << "left behind: " << f.path();
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The keys name failures and outcomes only where some sample has them: the small study's
// runs all hold, and a grid over k1 from 1e4 (no pose: Δx_d beyond the tip's radius) has
// failed cells.
TEST(StudyMaps, MarksFailuresOnlyWhereThereAreSome) {
  const StudyDesign held = load_study(write_study("all_held", kSmallStudy).string());
  StudyRunOptions o{fresh_dir("maps_held")};
  run_study(held, o);
  long failed = 0;
  for (const MapCell& c : read_map_cells(held, o.dir / "samples.csv")) failed += c.failed;
  ASSERT_EQ(failed, 0);
  write_study_maps(held, o.dir, true);
  const std::string gp_held = read_text(o.dir / "map.gp");
  EXPECT_EQ(gp_held.find("not held"), std::string::npos) << gp_held;
  EXPECT_NE(gp_held.find("with image"), std::string::npos) << gp_held;
  // Its scatter's key: the one outcome there is.
  const std::string scatter = read_text(o.dir / "scatter.gp");
  EXPECT_NE(scatter.find("title 'held'"), std::string::npos) << scatter;
  for (const char* absent : {"contact_lost", "tip_crushed", "off_face", "past_rim", "'failed'", "unstable"})
    EXPECT_EQ(scatter.find(absent), std::string::npos) << absent << "\n" << scatter;

  const StudyDesign failing = load_study(write_study("some_fail", R"(scenario = "paper"
[set]
t_end = 0.2
[[axis]]
name = "k1"
values = [1e4, 3e5]
[[axis]]
name = "spin_rate0"
values = [0.0, 5.0]
)").string());
  StudyRunOptions of{fresh_dir("maps_failing")};
  run_study(failing, of);
  failed = 0;
  for (const MapCell& c : read_map_cells(failing, of.dir / "samples.csv")) failed += c.failed;
  ASSERT_EQ(failed, 2);  // k1 = 1e4 with both kicks
  write_study_maps(failing, of.dir, true);
  const std::string gp_failing = read_text(of.dir / "map.gp");
  EXPECT_NE(gp_failing.find("some samples not held (grasp failed)"), std::string::npos) << gp_failing;
}

}  // namespace
