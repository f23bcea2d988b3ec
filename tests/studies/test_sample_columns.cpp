// The table of samples.csv's columns against what it feeds: the file's header, a row, the
// maps' metric check, and the columns table of docs/studies.md.
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "softpinch/io/csv.hpp"
#include "softpinch/studies/sample_columns.hpp"
#include "softpinch/studies/study_design.hpp"
#include "softpinch/studies/study_run.hpp"
#include "softpinch/studies/study_sample.hpp"

namespace softpinch::studies {
namespace {

struct DocRow {
  std::string name, unit, meaning;
};

// The rows of the samples.csv table in docs/studies.md that name one column each:
// | `name` | unit | meaning |
std::vector<DocRow> documented_columns() {
  std::ifstream in(std::string(SOFTPINCH_SOURCE_DIR) + "/docs/studies.md");
  EXPECT_TRUE(in) << "docs/studies.md not found";
  std::string line;
  bool in_section = false;
  std::vector<DocRow> rows;
  const std::regex row(R"(^\| `([A-Za-z_0-9]+)` \|\s*([^|]*?)\s*\| (.*) \|$)");
  while (std::getline(in, line)) {
    if (line == "### samples.csv") in_section = true;
    else if (in_section && line.rfind("### ", 0) == 0) break;
    std::smatch m;
    if (in_section && std::regex_match(line, m, row)) {
      rows.push_back({m[1], m[2], m[3]});
    }
  }
  return rows;
}

TEST(SampleColumns, TheDocsTableListsEveryColumnInOrderWithItsUnitAndMeaning) {
  std::vector<DocRow> docs = documented_columns();
  ASSERT_FALSE(docs.empty());
  ASSERT_EQ(docs.front().name, "sample");  // the index, before the inputs and the table's columns
  docs.erase(docs.begin());
  const auto columns = sample_columns();
  ASSERT_EQ(docs.size(), columns.size());
  for (size_t k = 0; k < columns.size(); ++k) {
    EXPECT_EQ(docs[k].name, columns[k].name) << "row " << k;
    EXPECT_EQ(docs[k].unit, columns[k].unit) << columns[k].name;
    EXPECT_EQ(docs[k].meaning, columns[k].meaning) << columns[k].name;
  }
}

TEST(SampleColumns, EachColumnHasExactlyOneWayToBeComputed) {
  for (const SampleColumn& c : sample_columns()) {
    EXPECT_EQ(c.kind == ColumnKind::number, c.number != nullptr) << c.name;
    EXPECT_EQ(c.kind != ColumnKind::number, c.text != nullptr) << c.name;
    EXPECT_EQ(find_sample_column(c.name), &c);
  }
  EXPECT_EQ(find_sample_column("no_such_column"), nullptr);
}

TEST(SampleColumns, TheHeaderIsTheTableWithAndWithoutStabilityAndSensitivity) {
  for (int k = 0; k < 6; ++k) {
    const bool stability = k % 2 == 1;
    const SensitivityMethod method = k < 2 ? SensitivityMethod::none : k < 4 ? SensitivityMethod::sobol
                                                                             : SensitivityMethod::morris;
    StudyDesign d;
    d.evaluate.stability = stability;
    d.sensitivity.method = method;
    std::string expected = "sample";
    for (const SampleColumn& c : sample_columns())
      if ((stability || !c.with_stability) && (c.sensitivity == SensitivityMethod::none || c.sensitivity == method))
        expected += "," + std::string(c.name);
    EXPECT_EQ(expected.find("sobol_block") != std::string::npos, method == SensitivityMethod::sobol);
    EXPECT_EQ(expected.find("morris_step") != std::string::npos, method == SensitivityMethod::morris);
    EXPECT_EQ(samples_csv_header(d), expected);
    // A row has a field for every column of the header.
    SampleResult r;
    r.simulated = true;
    r.error = "a \"quoted\" error";
    std::string line = samples_csv_row(d, r);
    ASSERT_EQ(line.back(), '\n');
    line.pop_back();
    const std::vector<std::string> fields = io::split_csv_line(line);
    EXPECT_EQ(fields.size(), io::split_csv_line(expected).size());
    EXPECT_EQ(fields.back(), "a \"quoted\" error");
  }
}

TEST(SampleColumns, AMapMayShowEveryNumericColumnAndOnlyThose) {
  std::vector<std::string> numeric;
  for (const SampleColumn& c : sample_columns())
    if (c.kind == ColumnKind::number) numeric.emplace_back(c.name);
  EXPECT_EQ(numeric_sample_columns(), numeric);
  EXPECT_EQ(numeric.front(), "t_stop");
  EXPECT_EQ(numeric.back(), "balance_residual");
}

// What a row read back may hold: every word the run writes into a text column is in its
// closed set and nothing else is; numbers read as finite numbers or are empty; a sensitivity
// column is what the index gives.
TEST(SampleColumns, AFieldIsOfItsColumnsKindOrRefused) {
  const SampleColumn& status = *find_sample_column("status");
  for (const char* word : {"held", "contact_lost", "tip_crushed", "off_face", "past_rim", "failed"})
    EXPECT_EQ(sample_field_refusal(status, word, {}), "") << word;
  EXPECT_EQ(sample_field_refusal(status, "banana", {}),
            "allowed is held, contact_lost, tip_crushed, off_face, past_rim, failed");
  EXPECT_NE(sample_field_refusal(status, "", {}), "");
  const SampleColumn& failure = *find_sample_column("failure");
  EXPECT_EQ(sample_field_refusal(failure, "", {}), "");
  EXPECT_EQ(sample_field_refusal(failure, "bad_input", {}), "");
  EXPECT_NE(sample_field_refusal(failure, "crashed", {}).find("allowed is empty, bad_input"), std::string::npos);
  for (const char* v : {"own_run", "settled", "ipopt", "nlopt", ""})
    EXPECT_EQ(sample_field_refusal(*find_sample_column("equilibrium_source"), v, {}), "") << v;
  EXPECT_NE(sample_field_refusal(*find_sample_column("verdict"), "stable", {}), "");
  const SampleColumn& t_stop = *find_sample_column("t_stop");
  for (const char* v : {"", "0.2", "-1.5e-3", "5e-324"}) EXPECT_EQ(sample_field_refusal(t_stop, v, {}), "") << v;
  for (const char* v : {"notanumber", "1e999", "nan", "inf", "0x1p3", " 1"})
    EXPECT_EQ(sample_field_refusal(t_stop, v, {}), "allowed is a finite number, or empty for none") << v;
  EXPECT_EQ(sample_field_refusal(*find_sample_column("error"), "anything, \"at all\"", {}), "");
  SampleInputs in;
  in.sobol_block = "A";
  in.sobol_base = 3;
  EXPECT_EQ(sample_field_refusal(*find_sample_column("sobol_block"), "A", in), "");
  EXPECT_EQ(sample_field_refusal(*find_sample_column("sobol_block"), "B", in), "the design gives this sample A");
  EXPECT_EQ(sample_field_refusal(*find_sample_column("sobol_base"), "4", in), "the design gives this sample 3");
  // Every word a result can be written with is allowed.
  for (Status s : {Status::held, Status::contact_lost, Status::tip_crushed, Status::off_face, Status::past_rim}) {
    SampleResult r;
    r.simulated = true;
    r.status = s;
    EXPECT_EQ(sample_field_refusal(status, std::string(r.status_text()), {}), "") << r.status_text();
  }
}

}  // namespace
}  // namespace softpinch::studies
