// trajectory.csv: one row per sample, columns named in docs/outputs.md.
#pragma once

#include <set>
#include <string>

#include "softpinch/observables.hpp"
#include "softpinch/io/output_file.hpp"

namespace softpinch::io {

// Formats rows into a staged file of the command's OutputSet (output_file.hpp), so the
// trajectory appears under its name only with the rest of the run's outputs.
class TrajectoryWriter {
 public:
  // Writes the header row.
  explicit TrajectoryWriter(AtomicFile& file);
  void write(double t, const Observables& o);
  static std::string header();

  // Non-finite values are written as `nan`, `inf` or `-inf` (what CSV readers read back),
  // and counted here so that the run can flag them (summary.json, the exit code).
  long rows() const { return rows_; }
  long non_finite_rows() const { return non_finite_rows_; }
  double first_non_finite_t() const { return first_non_finite_t_; }  // NaN when none
  const std::set<std::string>& non_finite_columns() const { return non_finite_columns_; }

 private:
  AtomicFile& file_;
  std::string row_;
  long rows_ = 0, non_finite_rows_ = 0;
  double first_non_finite_t_;
  std::set<std::string> non_finite_columns_;
};

}  // namespace softpinch::io
