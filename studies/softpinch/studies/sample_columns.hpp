// The columns of samples.csv after the sample index and the inputs: one table (name, unit,
// meaning, how each is computed from a SampleResult) from which the file's header and rows,
// the check of a map's metric, the maps' axis labels and the columns table of
// docs/studies.md all come (a test holds the docs against it).
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "softpinch/studies/study_sample.hpp"

namespace softpinch::studies {

enum class ColumnKind {
  number,  // a double, shortest round-trip text; empty for none (NaN) or non-finite
  text,    // a word (a status, a name); may be empty
  quoted,  // one line of text in double quotes (the error), empty field when none
};

struct SampleColumn {
  std::string_view name;
  std::string_view unit;     // "" when none
  std::string_view meaning;  // one line, as docs/studies.md says it
  ColumnKind kind;
  bool with_stability;       // written only when the design evaluates stability
  // How the column is computed; the other one is null.
  double (*number)(const SampleResult&);
  std::string (*text)(const SampleResult&);
  // Written only for a [sensitivity] design of this method (none: for every design).
  SensitivityMethod sensitivity = SensitivityMethod::none;
  // A text column's closed set of words (empty included where the column may be empty);
  // null: the column's text follows from the sample's index (the sensitivity columns).
  const std::vector<std::string>& (*words)() = nullptr;
};

// Whether design D's samples.csv has column C.
bool has_sample_column(const StudyDesign& d, const SampleColumn& c);

// Every column, in the file's order (sample and the inputs come before them).
std::span<const SampleColumn> sample_columns();

// The column NAME, or null.
const SampleColumn* find_sample_column(std::string_view name);

// The numeric columns' names, in the file's order: what a map's metric may be.
const std::vector<std::string>& numeric_sample_columns();

// Why FIELD, as read from samples.csv, cannot be column C of the row of the sample whose
// inputs are IN (the design's): a number that does not read as a finite number (empty is
// none), a word outside the column's closed set, or a sensitivity column other than the
// index gives; empty when it can. The error column may hold any text.
std::string sample_field_refusal(const SampleColumn& c, const std::string& field, const SampleInputs& in);

}  // namespace softpinch::studies
