// Study files of a test: a study design written into the test's own folder, and a small
// study shared by the study engine's tests and the maps'.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>

#include "test_files.hpp"

namespace softpinch::test {

// TEXT as test_root()/files/NAME.toml.
inline std::filesystem::path write_study(const std::string& name, const std::string& text) {
  const std::filesystem::path dir = test_root() / "files";
  std::filesystem::create_directories(dir);
  const std::filesystem::path p = dir / (name + ".toml");
  std::ofstream(p) << text;
  return p;
}

// A small map: c_phi ∈ {0, 1e-3} × spin_rate0 ∈ {0, 5}, 1.5 s runs, plus 3 random samples per
// cell of the contacts' mean position.
inline constexpr const char* kSmallStudy = R"(# a small test study
scenario = "paper"
[set]
t_end = 1.5
[[axis]]
name = "c_phi"
values = [0.0, 1e-3]
[[axis]]
name = "spin_rate0"
values = [0.0, 5.0]
[random]
method = "latin-hypercube"
samples = 3
seed = 7
[[random.input]]
name = "mean_Z0"
distribution = "uniform"
low = -6e-3
high = -4e-3
)";

}  // namespace softpinch::test
