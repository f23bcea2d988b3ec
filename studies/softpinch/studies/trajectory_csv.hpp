// trajectory.csv: one row per sample, columns named in docs/outputs.md.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>

#include "softpinch/observables.hpp"

namespace softpinch::studies {

// Streams rows to PATH.partial and renames it to PATH on finish(), so an interrupted run
// never leaves a file that looks complete.
class TrajectoryWriter {
 public:
  explicit TrajectoryWriter(std::filesystem::path path);
  ~TrajectoryWriter();
  void write(double t, const Observables& o);
  void finish();
  static std::string header();

 private:
  std::filesystem::path path_, partial_;
  std::ofstream out_;
  bool finished_ = false;
};

}  // namespace softpinch::studies
