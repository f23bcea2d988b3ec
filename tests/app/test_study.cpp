// The study command as a library call (app/study.hpp): the options refused together, a dry
// run's plan that writes nothing, the run with its maps, a redraw, a replay of one sample whose
// end state is its row's, and the design's warnings before anything runs.
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "study_files.hpp"
#include "test_files.hpp"
#include "softpinch/app/study.hpp"

namespace {

namespace fs = std::filesystem;
using namespace softpinch;
using namespace softpinch::test;

app::StudyRequest small_request(const std::string& dir) {
  app::StudyRequest req;
  req.study = write_study("small", kSmallStudy).string();
  req.out = dir;
  req.threads = "2";
  req.quiet = true;
  return req;
}

TEST(Study, RefusesOptionsOneOfWhichWouldBeIgnored) {
  struct Case {
    void (*set)(app::StudyRequest&);
    const char* message;
  };
  const Case cases[] = {
      {[](app::StudyRequest& r) { r.view = true; }, "--view: it views a replayed sample; it needs --sample I"},
      {[](app::StudyRequest& r) { r.sample = "3"; r.fresh = true; }, "--sample 3 with --fresh"},
      {[](app::StudyRequest& r) { r.plot_only = true; r.plot = false; }, "--plot-only with --no-plot"},
      {[](app::StudyRequest& r) { r.threads = "0"; }, "--threads 0"},
      {[](app::StudyRequest& r) { r.threads = "4097"; }, "--threads 4097"},
      {[](app::StudyRequest& r) { r.study.clear(); }, "a study is required"},
  };
  for (const Case& c : cases) {
    app::StudyRequest req = small_request(fresh_path("refused").string());
    c.set(req);
    try {
      app::study(req);
      ADD_FAILURE() << "accepted: " << c.message;
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(req.out)) << c.message;
  }
}

TEST(Study, DryRunPlansAndWritesNothing) {
  app::StudyRequest req = small_request(fresh_path("dry").string());
  req.dry_run = true;
  const app::StudyReport r = app::study(req);
  EXPECT_EQ(r.action, app::StudyAction::dry_run);
  EXPECT_EQ(r.plan, "would evaluate 12 samples into " + (fs::path(req.out) / "samples.csv").string());
  EXPECT_FALSE(fs::exists(req.out));
}

TEST(Study, RunsRedrawsAndReplaysASample) {
  app::StudyRequest req = small_request(fresh_path("run").string());
  std::vector<std::string> warnings;
  req.warning = [&](const std::string& w) { warnings.push_back(w); };
  const app::StudyReport r = app::study(req);
  ASSERT_EQ(r.action, app::StudyAction::run);
  EXPECT_EQ(r.summary.outcome, studies::StudyOutcome::completed);
  EXPECT_EQ(r.summary.evaluated, 12);
  EXPECT_TRUE(warnings.empty());
  ASSERT_TRUE(r.maps.has_value());
  EXPECT_TRUE(fs::exists(r.dir / "map.csv"));

  // The same request again finds every sample finished.
  const app::StudyReport again = app::study(req);
  EXPECT_EQ(again.summary.evaluated, 0);
  EXPECT_EQ(again.summary.resumed, 12);

  app::StudyRequest redraw = req;
  redraw.threads.clear();
  redraw.plot_only = true;
  fs::remove(r.dir / "map.csv");
  EXPECT_EQ(app::study(redraw).action, app::StudyAction::redraw);
  EXPECT_TRUE(fs::exists(r.dir / "map.csv"));

  app::StudyRequest replay = req;
  replay.threads.clear();
  replay.sample = "5";
  replay.plot = false;
  const app::StudyReport rp = app::study(replay);
  ASSERT_EQ(rp.action, app::StudyAction::replay);
  ASSERT_TRUE(rp.replay && rp.replay->run);
  EXPECT_EQ(rp.replay->sample.inputs.index, 5);
  EXPECT_EQ(rp.replay->run->run.final_state, rp.replay->sample.final_state);  // the same steps
}

TEST(Study, WarnsBeforeRunning) {
  app::StudyRequest req = small_request(fresh_path("warn").string());
  req.study = write_study("sobol_warn", R"(
[set]
t_end = 0.2
[random]
method = "sobol"
samples = 3
seed = 1
[[random.input]]
name = "rot0_x"
low = -0.1
high = 0.1
)").string();
  req.dry_run = true;
  std::vector<std::string> warnings;
  req.warning = [&](const std::string& w) { warnings.push_back(w); };
  app::study(req);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("not a power of 2"), std::string::npos) << warnings[0];
}

}  // namespace
