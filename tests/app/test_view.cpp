// The view's data (app/softpinch/app/view.hpp): every frame's points are those of
// the core kinematics at the run's states, the contact points lie on the faces, long runs
// are thinned to the frame budget and keep their last state, a failed run names the
// condition that failed, and the page is one file with no network address to load.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "softpinch/contact.hpp"
#include "softpinch/kinematics.hpp"
#include "softpinch/observables.hpp"
#include "softpinch/pose.hpp"
#include "softpinch/rotation.hpp"
#include "softpinch/simulator.hpp"
#include "softpinch/io/json_output.hpp"
#include "softpinch/io/scenario.hpp"
#include "softpinch/io/trajectory_csv.hpp"
#include "softpinch/app/simulate.hpp"
#include "softpinch/app/view.hpp"

namespace softpinch::app {
using namespace softpinch::io;
namespace {

struct PaperRun {
  ViewRun view;
  SimulationResult result;
  std::vector<Observables> obs;
};

// A run of the paper scenario, held in memory as `study --sample I --view` would hold it.
PaperRun run_paper(double t_end, const PoseSpec& spec = PoseSpec{}) {
  Parameters p;
  const Pose pose = build_initial_pose(p, spec);
  const Model model(p, pose.X.q);
  SimulationOptions opt;
  opt.t_end = t_end;
  PaperRun r;
  Workspace<double> ws;
  r.result = simulate(model, make_state(pose.X, Vec5<double>(Vec5<double>::Zero())), opt,
                      [&](double t, const StateVector<double>& y) {
                        r.view.samples.push_back(view_sample(model, t, y, ws));
                        r.obs.push_back(observe(model, y, ws));
                      });
  r.view.title = "test";
  r.view.params = p;
  r.view.status = std::string(status_name(r.result.status));
  r.view.dxd1 = model.dxd.dx1;
  r.view.dxd2 = model.dxd.dx2;
  return r;
}

Vec3<double> vec3(const nlohmann::json& a, std::size_t i) {
  return Vec3<double>(a.at(3 * i).get<double>(), a.at(3 * i + 1).get<double>(), a.at(3 * i + 2).get<double>());
}

TEST(View, FramesHoldTheCoreKinematicsOfEachState) {
  const PaperRun r = run_paper(0.2);
  ASSERT_EQ(r.result.status, Status::held);
  const auto j = nlohmann::json::parse(view_data_json(r.view));
  const auto& s = j.at("series");
  const std::size_t n = r.view.samples.size();
  ASSERT_EQ(j.at("meta").at("frames").get<std::size_t>(), n);
  EXPECT_EQ(j.at("meta").at("stride").get<int>(), 1);
  EXPECT_EQ(j.at("meta").at("status"), "held");
  EXPECT_TRUE(j.at("meta").at("failure").is_null());
  const Parameters& p = r.view.params;
  for (std::size_t i = 0; i < n; i += 10) {
    const Observables& o = r.obs[i];
    FingerKinematics<double> k;
    compute_finger_kinematics(p, o.q, k);
    // 7 significant digits: a few 1e-9 m on positions, 1e-7 on unit vectors.
    EXPECT_LT((vec3(s["x01"], i) - k.x01).norm(), 1e-8) << i;
    EXPECT_LT((vec3(s["x02"], i) - k.x02).norm(), 1e-8) << i;
    EXPECT_LT((vec3(s["a2"], i) - k.a2).norm(), 1e-6) << i;
    EXPECT_LT((vec3(s["w2"], i) - k.w2_q21).norm(), 1e-6) << i;
    EXPECT_LT((vec3(s["x"], i) - o.x).norm(), 1e-8) << i;
    // The frame's compressions and face coordinates are those the simulator observed.
    EXPECT_NEAR(s["dx1"][i].get<double>(), o.dx1, 1e-9) << i;
    EXPECT_NEAR(s["dx2"][i].get<double>(), o.dx2, 1e-9) << i;
    EXPECT_NEAR(s["Y2"][i].get<double>(), o.Y2, 1e-9) << i;
    EXPECT_NEAR(s["Z1"][i].get<double>(), o.Z1, 1e-9) << i;
    EXPECT_NEAR(s["rim2"][i].get<double>(), o.rim_angle2_deg, 1e-4) << i;
    EXPECT_NEAR(s["spin"][i].get<double>(), o.spin_rate, 1e-5 * (1 + std::abs(o.spin_rate))) << i;
    // Contact points on the faces X = −l1 and X = +l2, at Δx_i inside the tips' spheres.
    const Mat3<double> R = rotation_matrix(o.quat);
    const Vec3<double> xc1 = vec3(s["xc1"], i), xc2 = vec3(s["xc2"], i);
    EXPECT_NEAR((xc1 - o.x).dot(R.col(0)), -p.l1, 1e-8) << i;
    EXPECT_NEAR((xc2 - o.x).dot(R.col(0)), p.l2, 1e-8) << i;
    EXPECT_NEAR((xc1 - k.x01).norm(), p.r1 - o.dx1, 1e-8) << i;
    EXPECT_NEAR((xc2 - k.x02).norm(), p.r2 - o.dx2, 1e-8) << i;
  }
  // The saddle joint: a2 = Rx(q20) Rz(q21) e_y is perpendicular to its q21 axis Rx(q20) e_z.
  EXPECT_NEAR(vec3(s["a2"], n - 1).dot(vec3(s["w2"], n - 1)), 0, 1e-6);
}

TEST(View, LongRunsAreThinnedAndKeepTheirLastState) {
  PaperRun r = run_paper(0.3);
  const std::size_t n = r.view.samples.size();
  ASSERT_EQ(n, 151u);
  ViewOptions opt;
  opt.max_frames = 40;
  const auto j = nlohmann::json::parse(view_data_json(r.view, opt));
  const auto& t = j["series"]["t"];
  EXPECT_LE(t.size(), 40u);
  EXPECT_GE(t.size(), 30u);
  EXPECT_EQ(j["meta"]["frames"].get<std::size_t>(), t.size());
  EXPECT_DOUBLE_EQ(t.back().get<double>(), r.view.samples.back().t);
  EXPECT_EQ(t.front().get<double>(), 0.0);
  for (const char* name : {"x01", "xc2", "x"}) EXPECT_EQ(j["series"][name].size(), 3 * t.size()) << name;
  EXPECT_EQ(j["series"]["quat"].size(), 4 * t.size());
}

TEST(View, AFailedRunNamesTheMarginThatFailed) {
  PoseSpec spec;
  spec.mean_Z = 0.0145;  // half a millimetre from the faces' edge at d/2 = 15 mm: off_face at 0.19 s
  PaperRun r = run_paper(1.0, spec);
  ASSERT_NE(r.result.status, Status::held);
  const auto j = nlohmann::json::parse(view_data_json(r.view));
  const auto& meta = j["meta"];
  EXPECT_EQ(meta["status"], std::string(status_name(r.result.status)));
  EXPECT_FALSE(meta["held"].get<bool>());
  ASSERT_TRUE(meta["failure"].is_object());
  const std::string text = meta["failure"]["text"];
  const std::string margin = meta["failure"]["margin"];
  EXPECT_EQ(text.rfind(std::string(status_name(r.result.status)) + " at t = ", 0), 0u) << text;
  EXPECT_NE(text.find("margin " + margin), std::string::npos) << text;
  EXPECT_TRUE(meta["failure"]["contact"] == 1 || meta["failure"]["contact"] == 2);
  EXPECT_DOUBLE_EQ(meta["t_end"].get<double>(), r.result.t_end);
  if (r.result.status == Status::off_face) {
    EXPECT_NE(margin.find("d/2"), std::string::npos) << margin;
  }
}

TEST(View, ReadsTheOutputsOfSimulate) {
  Scenario sc = load_scenario("paper");
  apply_setting(sc, "t_end=0.1");
  apply_setting(sc, "c_phi=0.002");
  validate_scenario(sc);
  const Pose pose = build_initial_pose(sc.params, resolved_pose(sc));
  const Model model(sc.params, pose.X.q);
  const auto dir = std::filesystem::temp_directory_path() / ("softpinch_test_view_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  Workspace<double> ws;
  std::vector<ViewSample> direct;
  {
    OutputSet set;
    TrajectoryWriter traj(set.add(dir / "trajectory.csv"));
    const auto res = simulate(model, make_state(pose.X, Vec5<double>(Vec5<double>::Zero())), sc.sim,
                              [&](double t, const StateVector<double>& y) {
                                traj.write(t, observe(model, y, ws));
                                direct.push_back(view_sample(model, t, y, ws));
                              });
    write_json(set.add(dir / "summary.json"), summary_json(sc, res, observe(model, res.final_state, ws), pose, model.dxd));
    set.commit();
  }
  const ViewRun run = read_view_run(dir);
  EXPECT_EQ(run.status, "held");
  EXPECT_EQ(run.title, "softpinch simulate paper");
  ASSERT_EQ(run.overrides.size(), 2u);
  EXPECT_EQ(run.params.c_phi, 0.002);
  EXPECT_EQ(run.params.L, sc.params.L);
  EXPECT_NEAR(run.dxd1, model.dxd.dx1, 1e-15);
  ASSERT_EQ(run.samples.size(), direct.size());
  for (std::size_t i = 0; i < direct.size(); ++i) {
    EXPECT_NEAR(run.samples[i].t, direct[i].t, 1e-12);
    EXPECT_LT((run.samples[i].q - direct[i].q).norm(), 1e-11);
    EXPECT_LT((run.samples[i].quat - direct[i].quat).norm(), 1e-11);
  }
  if (viewer_available()) {
    const ViewResult vr = write_view(dir);
    EXPECT_EQ(vr.file, dir / "view.html");
    EXPECT_EQ(vr.frames, direct.size());
    std::ifstream in(vr.file);
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string page = ss.str();
    EXPECT_EQ(page.size(), vr.bytes);
    EXPECT_EQ(page.rfind("<!doctype html>", 0), 0u);
    EXPECT_EQ(page.find("/*@SOFTPINCH_VIEW_DATA@*/"), std::string::npos);
    EXPECT_NE(page.find("\"format\":\"softpinch-view 1\""), std::string::npos);
    // One file: nothing is loaded from elsewhere.
    for (const char* ref : {"src=\"http", "href=\"http", "src='http", "<link ", "src=\"//"})
      EXPECT_EQ(page.find(ref), std::string::npos) << ref;
    EXPECT_FALSE(std::filesystem::exists(dir / "view.html.partial"));
  } else {
    EXPECT_THROW(write_view(dir), ViewError);
    EXPECT_FALSE(viewer_missing_reason().empty());
  }
  std::filesystem::remove_all(dir);
}

TEST(View, BadInputsAreNamed) {
  const auto dir = std::filesystem::temp_directory_path() / ("softpinch_test_view_bad_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  auto message = [&] {
    try {
      read_view_run(dir);
    } catch (const ViewError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message().find("summary.json not found"), std::string::npos) << message();
  std::ofstream(dir / "summary.json") << R"({"status": "held", "parameters": {}, "desired_compression": [0.001, 0.001]})";
  EXPECT_NE(message().find("trajectory.csv not found"), std::string::npos) << message();
  std::ofstream(dir / "trajectory.csv") << "t,q11\n0,0\n";
  EXPECT_NE(message().find("no column 'q20'"), std::string::npos) << message();
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace softpinch::app
