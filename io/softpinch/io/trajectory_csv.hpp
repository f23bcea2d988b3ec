// trajectory.csv: one row per sample, columns named in docs/outputs.md. The row's values are
// one table (trajectory_row), shared by the file and by runs held in memory.
#pragma once

#include <array>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "softpinch/observables.hpp"
#include "softpinch/io/output_file.hpp"

namespace softpinch::io {

inline constexpr int kTrajectoryColumns = 47;
using TrajectoryRow = std::array<double, kTrajectoryColumns>;

// The columns' names, in order (the file's header).
const std::vector<std::string>& trajectory_columns();

// The values of one sample, unrounded, in the columns' order.
TrajectoryRow trajectory_row(double t, const Observables& o);

// The rows with a non-finite value: how many, the first one's t, and which columns.
struct NonFiniteRows {
  long rows = 0;
  double first_t = std::numeric_limits<double>::quiet_NaN();
  std::set<std::string> columns;
  void add(const TrajectoryRow& row);
};

// Formats rows into a staged file of the command's OutputSet (output_file.hpp), so the
// trajectory appears under its name only with the rest of the run's outputs. t is written
// with 9 significant digits, every other column with 12.
class TrajectoryWriter {
 public:
  // Writes the header row.
  explicit TrajectoryWriter(AtomicFile& file);
  void write(double t, const Observables& o) { write(trajectory_row(t, o)); }
  void write(const TrajectoryRow& row);
  static std::string header();

  // Non-finite values are written as `nan`, `inf` or `-inf` (what CSV readers read back),
  // and counted here so that the run can flag them (summary.json, the exit code).
  long rows() const { return rows_; }
  const NonFiniteRows& non_finite() const { return non_finite_; }
  long non_finite_rows() const { return non_finite_.rows; }
  double first_non_finite_t() const { return non_finite_.first_t; }  // NaN when none
  const std::set<std::string>& non_finite_columns() const { return non_finite_.columns; }

 private:
  AtomicFile& file_;
  std::string row_;
  long rows_ = 0;
  NonFiniteRows non_finite_;
};

}  // namespace softpinch::io
