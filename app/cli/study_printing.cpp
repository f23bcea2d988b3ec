// What the study commands print of a study's results: its pictures and its basin fractions.
#include "study_printing.hpp"

#include <cstdio>

namespace softpinch::cli {

void print_maps(const app::StudyMaps& maps) {
  for (const auto& p : maps.images) std::printf("  picture       %s\n", p.string().c_str());
  if (!maps.message.empty()) std::printf("  pictures      not drawn: %s\n", maps.message.c_str());
}

void print_fraction(const char* what, const nlohmann::json& p) {
  std::printf("  basin         %s %.4g +- %.2g (95 %% Wilson %.4g to %.4g; %lld of %lld)\n", what,
              p["fraction"].get<double>(), p["standard_error"].get<double>(), p["wilson95_low"].get<double>(),
              p["wilson95_high"].get<double>(), p["successes"].get<long long>(), p["trials"].get<long long>());
}

void print_status_counts(const nlohmann::json& statistics) {
  std::string counts;
  for (const auto& [k, v] : statistics["counts_by_status"].items())
    counts += (counts.empty() ? "" : ", ") + k + " " + v.dump();
  std::printf("  status        %s\n", counts.c_str());
}

void print_written(const std::filesystem::path& dir) {
  std::printf("  wrote         %s, %s\n", (dir / "samples.csv").string().c_str(), (dir / "study.json").string().c_str());
}

}  // namespace softpinch::cli
