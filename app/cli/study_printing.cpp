// What the study commands print of a study's results: its pictures and its basin fractions.
#include "study_printing.hpp"

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "softpinch/io/number_format.hpp"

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

namespace {

std::string short_number(const nlohmann::json& v) {
  if (!v.is_number()) return "-";
  return io::format_digits(v.get<double>(), 2);
}

}  // namespace

void print_sensitivity(const studies::StudyDesign& d, const std::filesystem::path& dir, const nlohmann::json& statistics) {
  if (!statistics.contains("sensitivity")) return;
  const nlohmann::json& s = statistics["sensitivity"];
  const bool sobol = s["method"] == "sobol";
  // Per output, the inputs by their total index (Morris: by mu*), largest first.
  const char* key = sobol ? "ST" : "mu_star";
  const char* ci = sobol ? "ST_ci" : "mu_star_ci";
  for (const std::string& output : d.sensitivity.outputs) {
    const nlohmann::json& r = s["outputs"][output];
    std::vector<std::pair<double, std::string>> order;
    for (const auto& [name, x] : r["inputs"].items())
      order.emplace_back(x[key].is_number() ? x[key].get<double>() : -1e300, name);
    std::stable_sort(order.begin(), order.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    std::string line;
    for (const auto& [v, name] : order) {
      const auto& x = r["inputs"][name];
      line += (line.empty() ? "" : ", ") + name + " " + short_number(x[key]) + " [" + short_number(x[ci][0]) + ", " +
              short_number(x[ci][1]) + "]";
    }
    std::printf("  %-13s %s of %s (%lld used): %s\n", sobol ? "S_T" : "mu*", output.c_str(),
                sobol ? "Sobol'" : "Morris", static_cast<long long>(r["n_used"].get<long long>()), line.c_str());
  }
  if (!s["dummy"].is_null()) std::printf("  dummy         %s: varies no setting, so its runs repeat others and its indices are 0\n",
                                         s["dummy"].get<std::string>().c_str());
  std::printf("  wrote         %s, %s\n", (dir / "sensitivity.json").string().c_str(),
              (dir / "sensitivity.csv").string().c_str());
}

}  // namespace softpinch::cli
