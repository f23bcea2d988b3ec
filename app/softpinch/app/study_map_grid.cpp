#include "softpinch/app/study_map_grid.hpp"

#include <algorithm>
#include <fstream>
#include <set>

#include <nlohmann/json.hpp>

#include "softpinch/io/csv.hpp"
#include "softpinch/io/input_text.hpp"
#include "softpinch/studies/study_design.hpp"
#include "softpinch/studies/study_run.hpp"

namespace softpinch::app {

namespace fs = std::filesystem;

namespace {

// The settings a stiffness parameter name stands for.
std::set<std::string> stiffness_settings(const std::string& parameter) {
  if (parameter == "k") return {"k1", "k2"};
  if (parameter == "k1" || parameter == "k2") return {parameter};
  return {};
}

std::string joined(const std::set<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : " = ") + n;
  return s;
}

}  // namespace

StudyMapGrid read_stiffness_damping_map(const fs::path& dir, const std::string& parameter) {
  const std::set<std::string> wanted = stiffness_settings(parameter);
  if (wanted.empty())
    throw studies::StudyError("curve parameter '" + io::shown(parameter) + "': no stiffness; allowed are k (k1 = k2), k1, k2");
  const fs::path design = dir / "design.json", map = dir / "map.csv";
  for (const fs::path& f : {design, map})
    if (const auto why = io::special_file_refusal(f))
      throw studies::StudyError(*why + "; allowed is a study result folder");
  std::ifstream in(design);
  if (!in) throw studies::StudyError(design.string() + ": missing or unreadable; allowed is a study result folder");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception&) {
    throw studies::StudyError(design.string() + ": not JSON; allowed is a study result folder");
  }
  StudyMapGrid g;
  g.study = j.value("study", std::string("?"));
  std::vector<std::pair<std::set<std::string>, std::vector<double>>> axes;
  std::string described;
  try {
    for (const auto& a : j.at("axes")) {
      std::set<std::string> names = {a.at("name").get<std::string>()};
      for (const auto& t : a.at("tied")) names.insert(t.get<std::string>());
      axes.push_back({names, a.at("values").get<std::vector<double>>()});
      described += (described.empty() ? "" : ", ") + joined(names);
    }
  } catch (const nlohmann::json::exception&) {
    throw studies::StudyError(design.string() + ": no readable \"axes\"; allowed is a study's design.json");
  }
  const std::string allowed = "allowed is a study with two axes, " + joined(wanted) + " and c_phi";
  if (axes.size() != 2)
    throw studies::StudyError("study '" + g.study + "' in " + dir.string() + " has " + std::to_string(axes.size()) + " axes (" +
                     (described.empty() ? "none" : described) + "); " + allowed);
  int ik = -1, ic = -1;
  for (int a = 0; a < 2; ++a) {
    if (axes[a].first == wanted) ik = a;
    if (axes[a].first == std::set<std::string>{"c_phi"}) ic = a;
  }
  if (ik < 0 || ic < 0)
    throw studies::StudyError("study '" + g.study + "' in " + dir.string() + " has the axes " + described + "; " + allowed);
  g.stiffness = axes[ik].second;
  g.damping = axes[ic].second;
  for (double k : g.stiffness)
    if (!(k > 0)) throw studies::StudyError(design.string() + ": a stiffness of " + io::format_number(k) + "; allowed is k > 0");
  for (double c : g.damping)
    if (!(c >= 0)) throw studies::StudyError(design.string() + ": a c_phi of " + io::format_number(c) + "; allowed is c_phi >= 0");

  std::ifstream m(map);
  std::string line;
  if (!m || !std::getline(m, line))
    throw studies::StudyError(map.string() + ": missing; draw the study's maps first (softpinch study FILE --plot-only)");
  const std::vector<std::string> header = io::split_csv_line(line);
  auto column = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  };
  int c_metric = -1;
  for (int i = 0; i < static_cast<int>(header.size()); ++i)
    if (header[i].size() > 5 && header[i].ends_with("_mean")) c_metric = i;
  const int c_i[2] = {column("i0"), column("i1")}, c_failed = column("failed"), c_unstable = column("unstable");
  if (c_metric < 0 || c_i[0] < 0 || c_i[1] < 0 || c_failed < 0 || c_unstable < 0)
    throw studies::StudyError(map.string() + ": not a two-axis study map (needs i0, i1, METRIC_mean, failed, unstable)");
  g.metric = header[c_metric].substr(0, header[c_metric].size() - 5);
  const size_t expected = g.stiffness.size() * g.damping.size();
  while (std::getline(m, line)) {
    const std::vector<std::string> f = io::split_csv_line(line);
    if (f.size() != header.size()) throw studies::StudyError(map.string() + ": a row of " + std::to_string(f.size()) +
                                                    " fields under a header of " + std::to_string(header.size()));
    StudyMapGrid::Cell cell;
    try {
      const size_t idx[2] = {std::stoul(f[c_i[0]]), std::stoul(f[c_i[1]])};
      if (idx[ik] >= g.stiffness.size() || idx[ic] >= g.damping.size()) throw std::out_of_range("index");
      cell.stiffness = g.stiffness[idx[ik]];
      cell.damping = g.damping[idx[ic]];
      cell.value = f[c_metric].empty() ? std::nan("") : std::stod(f[c_metric]);
      cell.failed = std::stol(f[c_failed]);
      cell.unstable = std::stol(f[c_unstable]);
    } catch (const std::exception&) {
      throw studies::StudyError(map.string() + ": unreadable row '" + io::shown(line) + "'");
    }
    g.cells.push_back(cell);
  }
  if (g.cells.size() != expected)
    throw studies::StudyError(map.string() + " holds " + std::to_string(g.cells.size()) + " cells of " +
                     std::to_string(expected) + "; draw the study's maps again");
  return g;
}

}  // namespace softpinch::app
