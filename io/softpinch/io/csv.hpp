// Reading the CSV files softpinch writes (samples.csv, map.csv, branch.csv, ...): RFC 4180
// fields, a quoted field's "" read as one quote. The one reader every layer above io uses.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace softpinch::io {

// Why FILE, which a command reads back (a study's samples.csv or design.json, a run's
// trajectory.csv), may not be opened for reading: it exists and is not a regular file (a
// FIFO would block the open, a device never end); none when it is absent or regular (links
// followed). The caller names what to do.
std::optional<std::string> special_file_refusal(const std::filesystem::path& file);

// The fields of one line (without its line end), quoted fields unquoted.
std::vector<std::string> split_csv_line(std::string_view line);

// A whole file's text: its header's names and its rows, each as long as the header (short
// rows padded with empty fields); blank lines are skipped.
struct CsvTable {
  std::vector<std::string> names;
  std::vector<std::vector<std::string>> rows;
};
CsvTable parse_csv(std::string_view text);

}  // namespace softpinch::io
