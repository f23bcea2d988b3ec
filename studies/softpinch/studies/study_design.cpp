// The design's numbers: the names of its enums, the inputs of sample i and its scenario
// (study_design.hpp). Reading a study file is study_file.cpp's, its record design_record.cpp's.
#include "softpinch/studies/study_design.hpp"

#include <cmath>
#include <cstdint>

#include "softpinch/enum_names.hpp"
#include "softpinch/io/number_format.hpp"
#include "softpinch/studies/sensitivity_study.hpp"

namespace softpinch::studies {

namespace {

// The key of grid point g's random design.
std::uint64_t grid_seed(std::uint64_t seed, std::int64_t g) {
  return splitmix64(seed ^ splitmix64(static_cast<std::uint64_t>(g) + 1));
}

}  // namespace

constexpr Named<AxisScale> kAxisScaleNames[] = {
    {AxisScale::list, "list"}, {AxisScale::lin, "lin"}, {AxisScale::log, "log"}};

std::string_view axis_scale_name(AxisScale s) { return name_in(kAxisScaleNames, s, "list"); }

constexpr Named<Distribution> kDistributionNames[] = {
    {Distribution::uniform, "uniform"}, {Distribution::log_uniform, "log-uniform"}, {Distribution::normal, "normal"}};

std::string_view distribution_name(Distribution d) { return name_in(kDistributionNames, d, "uniform"); }

constexpr Named<EquilibriumSource> kEquilibriumSourceNames[] = {
    {EquilibriumSource::simulation, "simulation"}, {EquilibriumSource::ipopt, "ipopt"},
    {EquilibriumSource::nlopt, "nlopt"}};

std::string_view equilibrium_source_name(EquilibriumSource s) { return name_in(kEquilibriumSourceNames, s, "simulation"); }

double RandomInput::value(double u) const {
  switch (distribution) {
    case Distribution::uniform: return a + (b - a) * u;
    case Distribution::log_uniform: return std::exp(std::log(a) + (std::log(b) - std::log(a)) * u);
    case Distribution::normal: return a + b * normal_quantile(u);
  }
  return a;
}

std::int64_t StudyDesign::grid_points() const {
  std::int64_t g = 1;
  for (const auto& ax : axes) g *= static_cast<std::int64_t>(ax.values.size());
  return g;
}

std::vector<std::string> StudyDesign::input_names() const {
  std::vector<std::string> out;
  for (const auto& ax : axes) out.push_back(ax.name);
  for (const auto& in : random) out.push_back(in.name);
  for (const auto& in : sensitivity.inputs) out.push_back(in.name);
  return out;
}

std::vector<double> grid_values(const StudyDesign& d, std::int64_t g) {
  std::vector<double> out(d.axes.size());
  for (size_t a = d.axes.size(); a-- > 0;) {
    const auto n = static_cast<std::int64_t>(d.axes[a].values.size());
    out[a] = d.axes[a].values[static_cast<size_t>(g % n)];
    g /= n;
  }
  return out;
}

void sample_inputs(const StudyDesign& d, std::int64_t i, SampleInputs& out) {
  out.index = i;
  out.grid_point = i / d.replicates;
  out.replicate = i % d.replicates;
  out.values = grid_values(d, out.grid_point);
  const std::uint64_t key = grid_seed(d.seed, out.grid_point);
  for (size_t k = 0; k < d.random.size(); ++k) {
    const double u = design_coordinate(d.method, key, static_cast<std::uint64_t>(out.replicate),
                                       static_cast<std::uint64_t>(d.replicates), static_cast<int>(k));
    out.values.push_back(d.random[k].value(u));
  }
  if (d.sensitivity.active()) sensitivity_sample_inputs(d, i, out);
}

io::Scenario sample_scenario(const StudyDesign& d, const SampleInputs& in) {
  io::Scenario s = d.base;
  auto set_all = [&](const std::string& name, const std::vector<std::string>& tied, double v) {
    const std::string text = io::format_number(v);
    io::apply_setting(s, name + "=" + text);
    for (const auto& t : tied) io::apply_setting(s, t + "=" + text);
  };
  size_t k = 0;
  for (const auto& ax : d.axes) set_all(ax.name, ax.tied, in.values[k++]);
  for (const auto& r : d.random) set_all(r.name, r.tied, in.values[k++]);
  for (size_t m = 0; m < d.sensitivity.inputs.size(); ++m, ++k)
    if (static_cast<int>(m) != d.sensitivity.dummy)
      set_all(d.sensitivity.inputs[m].name, d.sensitivity.inputs[m].tied, in.values[k]);
  return s;
}

}  // namespace softpinch::studies
