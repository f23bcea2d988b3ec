#include "softpinch/io/csv.hpp"

#include <utility>

#include "softpinch/io/input_text.hpp"

namespace softpinch::io {

std::optional<std::string> special_file_refusal(const std::filesystem::path& file) {
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::status(file, ec);
  if (!std::filesystem::exists(st) || std::filesystem::is_regular_file(st)) return std::nullopt;
  return shown(file.string(), 4096) +
         (std::filesystem::is_directory(st) ? " is a folder" : " is not a regular file (a FIFO, a device or a socket)");
}

std::vector<std::string> split_csv_line(std::string_view line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (size_t k = 0; k < line.size(); ++k) {
    const char c = line[k];
    if (quoted) {
      if (c == '"' && k + 1 < line.size() && line[k + 1] == '"') {
        out.back() += '"';
        ++k;
      } else if (c == '"') {
        quoted = false;
      } else {
        out.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.emplace_back();
    } else {
      out.back() += c;
    }
  }
  return out;
}

CsvTable parse_csv(std::string_view text) {
  CsvTable t;
  bool header = true;
  while (!text.empty()) {
    const std::size_t end = text.find('\n');
    const std::string_view line = text.substr(0, end);
    text = end == std::string_view::npos ? std::string_view{} : text.substr(end + 1);
    if (line.empty()) continue;
    std::vector<std::string> fields = split_csv_line(line);
    if (header) {
      t.names = std::move(fields);
      header = false;
    } else {
      fields.resize(t.names.size());
      t.rows.push_back(std::move(fields));
    }
  }
  return t;
}

}  // namespace softpinch::io
