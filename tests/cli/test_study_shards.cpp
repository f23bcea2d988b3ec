// A study split into shards (`softpinch study FILE --shard I/N`, as the jobs of an array run
// it) and joined again (`softpinch study merge`): the partition, the merged result equal to
// one run's, and shards that are missing, incomplete, foreign or doubled refused by name.
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>

#include <gtest/gtest.h>

#include "cli_support.hpp"
#include "study_files.hpp"
#include <nlohmann/json.hpp>

#include "softpinch/studies/study_design.hpp"
#include "softpinch/studies/study_run.hpp"

namespace {

namespace fs = std::filesystem;
using namespace softpinch;
using namespace softpinch::test;
using namespace softpinch::studies;

// 40 samples of 2 s runs: 4 spin kicks x 10 random contact positions.
fs::path small_study(const std::string& name = "shards", double t_end = 2.0) {
  return write_spin_kick_study(name, {"a study to split", t_end, "1e-4", 4, "latin-hypercube", 5});
}

// Without --quiet: the tests read the summary it prints (a 2 s run prints no progress line).
std::string shard_run(const fs::path& study, const fs::path& dir, const std::string& extra = "") {
  return "study " + study.string() + " --no-plot --threads 2 --out " + dir.string() + " " + extra;
}

// The single run and three shards of small_study(), made once per test.
struct Shards {
  fs::path study, whole;
  std::vector<fs::path> dirs;
};

const Shards& shards() {
  static const Shards s = [] {
    Shards r;
    r.study = small_study();
    r.whole = fresh_path("whole");
    const CommandResult w = run(shard_run(r.study, r.whole));
    EXPECT_EQ(w.exit_code, 0) << w.out;
    for (int i = 1; i <= 3; ++i) {
      r.dirs.push_back(fresh_path("shard" + std::to_string(i)));
      const CommandResult c = run(shard_run(r.study, r.dirs.back(), "--shard " + std::to_string(i) + "/3"));
      EXPECT_EQ(c.exit_code, 0) << c.out;
      EXPECT_NE(c.out.find("shard " + std::to_string(i) + "/3"), std::string::npos) << c.out;
    }
    return r;
  }();
  return s;
}

TEST(StudyShard, PartitionsTheSamples) {
  for (std::int64_t n : {0, 1, 2, 10, 131, 132}) {
    for (std::int64_t N : {1, 2, 3, 7, 200}) {
      std::vector<int> hits(static_cast<size_t>(n), 0);
      std::int64_t sizes = 0;
      for (std::int64_t I = 1; I <= N; ++I) {
        const StudyShard s{I, N};
        sizes += s.size(n);
        for (std::int64_t k = 0; k < s.size(n); ++k) {
          const std::int64_t i = s.sample(k);
          ASSERT_LT(i, n);
          EXPECT_TRUE(s.contains(i));
          ++hits[static_cast<size_t>(i)];
        }
      }
      EXPECT_EQ(sizes, n) << n << " in " << N;
      for (int h : hits) EXPECT_EQ(h, 1);
    }
  }
  EXPECT_EQ(parse_shard("2/3"), (StudyShard{2, 3}));
  for (const char* bad : {"0/3", "4/3", "3", "a/3", "1/0", "1/3x", "-1/3", ""})
    EXPECT_THROW(parse_shard(bad), StudyError) << bad;
}

TEST(StudyShards, EachShardHoldsItsOwnSamples) {
  const Shards& s = shards();
  std::int64_t rows = 0;
  for (int I = 1; I <= 3; ++I) {
    const fs::path dir = s.dirs[static_cast<size_t>(I - 1)];
    EXPECT_EQ(read_json(dir / "design.json")["shard"], (nlohmann::json{{"index", I}, {"count", 3}}));
    EXPECT_EQ(read_json(dir / "design.json")["design_hash"], read_json(s.whole / "design.json")["design_hash"]);
    std::istringstream lines(read_file(dir / "samples.csv"));
    std::string line;
    std::getline(lines, line);
    while (std::getline(lines, line)) {
      EXPECT_EQ(std::stoll(line) % 3, I - 1) << line;
      ++rows;
    }
    EXPECT_FALSE(fs::exists(dir / "basin.csv"));  // fractions are the merged result's
    EXPECT_EQ(read_json(dir / "study.json")["shard"]["index"], I);
  }
  EXPECT_EQ(rows, 40);
}

TEST(StudyShards, ThreeShardsMergedEqualTheSingleRun) {
  const Shards& s = shards();
  const fs::path merged = fresh_path("merged");
  // Any order of the folders.
  const CommandResult r = run("study merge " + s.dirs[2].string() + " " + s.dirs[0].string() + " " +
                              s.dirs[1].string() + " --no-plot --out " + merged.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("40 from 3 shards"), std::string::npos) << r.out;
  EXPECT_EQ(read_file(merged / "samples.csv"), read_file(s.whole / "samples.csv"));
  EXPECT_EQ(read_file(merged / "basin.csv"), read_file(s.whole / "basin.csv"));
  const nlohmann::json a = read_json(merged / "study.json"), b = read_json(s.whole / "study.json");
  EXPECT_EQ(a["statistics"], b["statistics"]);
  EXPECT_EQ(a["design_hash"], b["design_hash"]);
  EXPECT_EQ(a["merged_from"].size(), 3u);
  EXPECT_FALSE(read_json(merged / "design.json").contains("shard"));
  // The merged folder is a finished study: running the study there finds everything done.
  const CommandResult again = run(shard_run(s.study, merged));
  ASSERT_EQ(again.exit_code, 0) << again.out;
  EXPECT_NE(again.out.find("0 evaluated now, 40 found finished"), std::string::npos) << again.out;
  // Its maps are drawn from the merged samples (their tables at least).
  const CommandResult maps = run("study merge " + s.dirs[0].string() + " " + s.dirs[1].string() + " " +
                                 s.dirs[2].string() + " --out " + merged.string());
  ASSERT_EQ(maps.exit_code, 0) << maps.out;
  EXPECT_TRUE(fs::exists(merged / "map.csv"));
}

TEST(StudyShards, AMissingShardIsNamedAndNothingWritten) {
  const Shards& s = shards();
  const fs::path merged = fresh_path("missing");
  const CommandResult r = run("study merge " + s.dirs[0].string() + " " + s.dirs[2].string() + " --out " + merged.string());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("shard 2/3 not given (13 samples)"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(merged));
}

TEST(StudyShards, AnUnfinishedShardListsTheSamplesItLacks) {
  const Shards& s = shards();
  // Shard 2/3 (samples 1, 4, 7, ...) with its rows of samples 4 and 10 gone and its last row
  // cut short, as a kill leaves it.
  const fs::path cut = fresh_path("cut2");
  fs::create_directories(cut);
  fs::copy_file(s.dirs[1] / "design.json", cut / "design.json");
  std::istringstream lines(read_file(s.dirs[1] / "samples.csv"));
  std::ofstream out(cut / "samples.csv", std::ios::binary);
  std::string line, last;
  while (std::getline(lines, line)) {
    if (line.rfind("4,", 0) == 0 || line.rfind("10,", 0) == 0) continue;
    if (!last.empty()) out << last << "\n";
    last = line;
  }
  out << last.substr(0, 10);
  out.close();
  const fs::path merged = fresh_path("unfinished");
  const CommandResult r =
      run("study merge " + s.dirs[0].string() + " " + cut.string() + " " + s.dirs[2].string() + " --out " + merged.string());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("shard 2/3 (" + cut.string() + ") lacks 3 of its 13 samples: 4, 10, 37"), std::string::npos)
      << r.out;
  EXPECT_FALSE(fs::exists(merged));
  // Running the shard again finishes it, and then the merge goes through.
  const CommandResult again = run(shard_run(s.study, cut, "--shard 2/3"));
  ASSERT_EQ(again.exit_code, 0) << again.out;
  EXPECT_NE(again.out.find("3 evaluated now, 10 found finished"), std::string::npos) << again.out;
  const CommandResult ok =
      run("study merge " + s.dirs[0].string() + " " + cut.string() + " " + s.dirs[2].string() + " --no-plot --out " +
          merged.string());
  ASSERT_EQ(ok.exit_code, 0) << ok.out;
  EXPECT_EQ(read_file(merged / "samples.csv"), read_file(s.whole / "samples.csv"));
}

TEST(StudyShards, AForeignOrDoubledShardIsRefusedByName) {
  const Shards& s = shards();
  // Shard 2/3 of another design (a longer run).
  const fs::path other_study = small_study("shards_other", 2.5);
  const fs::path foreign = fresh_path("foreign2");
  const CommandResult f = run(shard_run(other_study, foreign, "--shard 2/3"));
  ASSERT_EQ(f.exit_code, 0) << f.out;
  const fs::path merged = fresh_path("foreign_merged");
  CommandResult r =
      run("study merge " + s.dirs[0].string() + " " + foreign.string() + " " + s.dirs[2].string() + " --out " +
          merged.string());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find(foreign.string() + " holds design"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("study 'shards_other'"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(merged));

  r = run("study merge " + s.dirs[0].string() + " " + s.dirs[1].string() + " " + s.dirs[1].string() + " --out " +
          merged.string());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("shard 2/3 is given twice"), std::string::npos) << r.out;

  r = run("study merge " + s.dirs[0].string() + " " + s.whole.string() + " --out " + merged.string());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find(s.whole.string() + " holds shard 1/1"), std::string::npos) << r.out;

  r = run("study merge " + s.dirs[0].string() + " " + (test_root() / "nosuch").string() + " --out " + merged.string());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find((test_root() / "nosuch").string()), std::string::npos) << r.out;

  r = run("study merge " + s.dirs[0].string() + " " + s.dirs[1].string() + " " + s.dirs[2].string() + " --out " +
          s.dirs[1].string());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("is the folder of shard 2/3"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(merged));
}

TEST(StudyShards, AShardFolderKeepsItsShard) {
  const Shards& s = shards();
  // Shard 1/3 into shard 2/3's folder, or the whole study into a shard's: refused.
  CommandResult r = run(shard_run(s.study, s.dirs[1], "--shard 1/3"));
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("holds shard 2/3 of this design, not shard 1/3"), std::string::npos) << r.out;
  r = run(shard_run(s.study, s.dirs[1]));
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("not the whole study"), std::string::npos) << r.out;
  for (const char* bad : {"0/3", "4/3", "x"}) {
    r = run(shard_run(s.study, fresh_path("bad_shard"), std::string("--shard ") + bad));
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.out;
    EXPECT_NE(r.out.find("--shard"), std::string::npos) << r.out;
  }
}

}  // namespace
