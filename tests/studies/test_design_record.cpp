// The design's record (design_record.cpp): design.json holds every resolved number, the hash
// follows the design and nothing else, and the --dry-run description lists what will run.
#include <cctype>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "study_files.hpp"

#include "softpinch/studies/study_design.hpp"

namespace {

using namespace softpinch::test;
using namespace softpinch::studies;

TEST(DesignRecord, JsonHoldsTheResolvedDesign) {
  const StudyDesign d = load_study(write_study("record", kSmallStudy).string());
  const nlohmann::json j = design_json(d);
  EXPECT_EQ(j["study"], "record");
  EXPECT_EQ(j["grid_points"], 4);
  EXPECT_EQ(j["sample_count"], 12);
  ASSERT_EQ(j["axes"].size(), 2u);
  EXPECT_EQ(j["axes"][0]["name"], "c_phi");
  EXPECT_EQ(j["axes"][0]["values"], nlohmann::json::array({0.0, 1e-3}));
  EXPECT_EQ(j["random"]["method"], "latin-hypercube");
  EXPECT_EQ(j["random"]["seed"], 7);
  EXPECT_EQ(j["random"]["samples_per_grid_point"], 3);
  EXPECT_EQ(j["random"]["inputs"][0]["low"], -6e-3);
  EXPECT_EQ(j["parameters"]["t_end"], 1.5);  // the [set] override is in the base scenario
  const nlohmann::json normal = random_input_json(RandomInput{"k1", {"k2"}, Distribution::normal, 1e5, 1e4});
  EXPECT_EQ(normal["mean"], 1e5);
  EXPECT_EQ(normal["sd"], 1e4);
  EXPECT_FALSE(normal.contains("low"));
  EXPECT_EQ(normal["tied"], nlohmann::json::array({"k2"}));
}

TEST(DesignRecord, HashFollowsTheDesignNotItsName) {
  const StudyDesign d = load_study(write_study("hash_a", kSmallStudy).string());
  const std::string h = design_hash(d);
  ASSERT_EQ(h.size(), 16u);
  for (char c : h) EXPECT_TRUE(std::isxdigit(static_cast<unsigned char>(c)) && !std::isupper(c)) << h;
  EXPECT_EQ(design_hash(load_study(write_study("hash_b", kSmallStudy).string())), h);  // a renamed copy
  EXPECT_NE(design_hash(load_study(write_study("hash_a", kSmallStudy).string(), {"t_end=2"})), h);
  std::string other = kSmallStudy;
  other.replace(other.find("values = [0.0, 1e-3]"), 20, "values = [0.0, 2e-3]");
  EXPECT_NE(design_hash(load_study(write_study("hash_c", other).string())), h);
}

TEST(DesignRecord, DescriptionListsWhatWillRun) {
  const StudyDesign d = load_study(write_study("described", kSmallStudy).string());
  const std::string text = describe_design(d);
  for (const std::string& part : std::vector<std::string>
       {"study described (", "design " + design_hash(d), "  | a small test study",
        "samples       12 = 4 grid points x 3 random samples",
        "axis          c_phi: 2 values, list, from 0 to 0.001 [0, 0.001]",
        "random        latin-hypercube, seed 7", "input         mean_Z0: uniform on (-0.006, -0.004)",
        "evaluates     simulation of 1.5 s"})
    EXPECT_NE(text.find(part), std::string::npos) << part << "\nin:\n" << text;
}

// What the hash hashes is what the record check compares: the design without its name, how
// it ran, and the sensitivity estimate's outputs, bootstrap and confidence.
TEST(DesignRecord, TheIdentityLeavesOutWhatTheRowsDoNotDependOn) {
  const StudyDesign d = load_study(write_study("identity", kSmallStudy).string());
  nlohmann::json j = design_json(d);
  const nlohmann::json id = design_identity(j);
  EXPECT_FALSE(id.contains("study"));
  EXPECT_TRUE(id.contains("axes"));
  for (const char* key : {"design_hash", "version", "study_file", "sets", "shard", "study"}) {
    nlohmann::json k = j;
    k[key] = "edited";
    EXPECT_EQ(design_identity(k), id) << key;
  }
  j["sensitivity"] = {{"method", "sobol"}, {"outputs", {"held"}}, {"bootstrap", 100}, {"confidence", 0.95}};
  nlohmann::json other = j;
  other["sensitivity"]["outputs"] = {"held", "t_stop"};
  other["sensitivity"]["bootstrap"] = 5;
  other["sensitivity"]["confidence"] = 0.5;
  EXPECT_EQ(design_identity(other), design_identity(j));
  other["sensitivity"]["method"] = "morris";
  EXPECT_NE(design_identity(other), design_identity(j));
  EXPECT_EQ(design_identity(nlohmann::json::array()), nlohmann::json::array());  // not a record: as it is
}

}  // namespace
