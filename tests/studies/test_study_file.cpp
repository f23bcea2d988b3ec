// The study file's reader (study_file.cpp, study_file_internal.hpp): axes with ranges, ties and
// listed values, the Sobol warning, and a one-line refusal naming the key, the value and what
// is allowed for every kind of bad file. ([sensitivity]: test_sensitivity_study.cpp.)
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "study_files.hpp"

#include "softpinch/studies/study_design.hpp"

namespace {

using softpinch::io::Scenario;
using softpinch::test::write_study;
using namespace softpinch::studies;

TEST(StudyFile, ResolvesAxesTiesAndSampleCount) {
  const std::filesystem::path f = write_study("axes", R"(
scenario = "paper"
[[axis]]
name = "k1"
tied = ["k2"]
from = 1e4
to = 1e6
n = 5
scale = "log"
[[axis]]
name = "c_phi"
values = [1e-4, 0.0]
from = 1e-6
to = 1e-2
n = 3
scale = "log"
)");
  const StudyDesign d = load_study(f.string());
  ASSERT_EQ(d.axes.size(), 2u);
  EXPECT_EQ(d.axes[0].values.front(), 1e4);
  EXPECT_EQ(d.axes[0].values.back(), 1e6);  // end points exact, not exp(log(...))
  EXPECT_EQ(d.axes[0].values[2], 1e5);  // to 15 digits: the decade itself
  // The listed values join the range, sorted, once each: 0, 1e-6, 1e-4, 1e-2.
  EXPECT_EQ(d.axes[1].values, (std::vector<double>{0.0, 1e-6, 1e-4, 1e-2}));
  EXPECT_EQ(d.sample_count(), 20);
  SampleInputs in;
  sample_inputs(d, 7, in);  // grid point 7 = (k index 1, c_phi index 3), the last axis fastest
  EXPECT_EQ(in.values[0], d.axes[0].values[1]);
  EXPECT_EQ(in.values[1], 1e-2);
  const Scenario s = sample_scenario(d, in);
  EXPECT_EQ(s.params.k1, d.axes[0].values[1]);
  EXPECT_EQ(s.params.k2, s.params.k1);  // tied
  EXPECT_EQ(s.params.c_phi, 1e-2);
}

TEST(StudyFile, SobolWarnsWhenNotAPowerOfTwo) {
  const StudyDesign d = load_study(write_study("sobol", R"(
[random]
method = "sobol"
samples = 100
seed = 1
[[random.input]]
name = "rot0_x"
low = -0.1
high = 0.1
)").string());
  ASSERT_EQ(d.warnings.size(), 1u);
  EXPECT_NE(d.warnings[0].find("not a power of 2"), std::string::npos);
}

TEST(StudyFile, BadFilesNameTheKeyTheValueAndWhatIsAllowed) {
  struct Case {
    const char* text;
    const char* message;
  };
  const Case cases[] = {
      {"[[axis]]\nname = \"k9\"\nvalues = [1.0]\n", "name = \"k9\": unknown setting"},
      {"[[axis]]\nname = \"method\"\nvalues = [1.0]\n", "not a number setting"},
      {"[[axis]]\nname = \"c_phi\"\nfrom = 0.0\nto = 1e-2\nn = 4\nscale = \"log\"\n", "a log scale needs from > 0"},
      {"[[axis]]\nname = \"c_phi\"\nfrom = 1e-6\nto = 1e-2\nn = 4\nscale = \"cubic\"\n", "scale = \"cubic\": allowed is one of"},
      {"[[axis]]\nname = \"c_phi\"\nvalues = [-1.0]\n", "c_phi takes the value -1: allowed is"},
      {"[[axis]]\nname = \"c_phi\"\nfrom = 1e-6\nto = 1e-2\n", "a range needs all of from, to and n"},
      {"[[axis]]\nname = \"c_phi\"\nfrom = 1e-6\nto = 1e-2\nn = 0\n", "n = 0: allowed is an integer from 1"},
      {"[[axis]]\nname = \"k1\"\nvalues = [1e5]\n[[axis]]\nname = \"k2\"\nvalues = [1e5]\ntied = [\"k1\"]\n",
       "varied by more than one"},
      {"[random]\nsamples = 4\n[[random.input]]\nname = \"rot0_x\"\n", "[random] needs seed"},
      {"[random]\nseed = 1\nsamples = 4\n[[random.input]]\nname = \"rot0_x\"\nlow = 1.0\nhigh = 0.0\n",
       "allowed is low < high"},
      {"[random]\nseed = 1\nsamples = 4\n[[random.input]]\nname = \"k1\"\ndistribution = \"normal\"\nmean = 1e5\n",
       "needs mean and sd"},
      {"[random]\nseed = 1\nsamples = 4\n[[random.input]]\nname = \"k1\"\ndistribution = \"gamma\"\n",
       "distribution = \"gamma\": allowed is one of"},
      {"[random]\nseed = 1\nsamples = 4\nmethod = \"halton\"\n", "method = \"halton\""},
      {"[evaluate]\nequilibrium = \"newton\"\n", "equilibrium = \"newton\": allowed is one of"},
      {"[evaluate]\nspin_sample_spacing = 0.0\n", "spin_sample_spacing = 0: allowed is a number of seconds > 0"},
      {"[maps]\nmetric = \"speed\"\n", "metric = \"speed\": allowed is one of"},
      {"[set]\nk1 = -1.0\n", "k1"},
      // Read as a scenario file reads them: a quoted number or boolean is a string.
      {"[set]\nk1 = \"3e5\"\n", "[set] k1 = \"3e5\": allowed is a finite number > 0"},
      {"[set]\ngravity_compensation = \"true\"\n", "[set] gravity_compensation = \"true\": allowed is true or false"},
      {"[set]\nmethod = 4\n", "[set] method = 4: allowed is one of"},
      {"scenario = \"nosuch\"\n", "scenario = \"nosuch\""},
      {"colour = \"red\"\n", "unknown key 'colour'"},
  };
  int k = 0;
  for (const Case& c : cases) {
    const std::filesystem::path f = write_study("bad" + std::to_string(k++), c.text);
    try {
      load_study(f.string());
      ADD_FAILURE() << "accepted:\n" << c.text;
    } catch (const StudyError& e) {
      EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos) << c.text << "\ngave: " << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    }
  }
}

}  // namespace
