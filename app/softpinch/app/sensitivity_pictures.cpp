#include "softpinch/app/sensitivity_pictures.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "softpinch/io/gnuplot.hpp"
#include "softpinch/io/number_format.hpp"
#include "softpinch/studies/sample_columns.hpp"
#include "softpinch/studies/sensitivity_results.hpp"

namespace softpinch::app {

namespace fs = std::filesystem;

namespace {

double value_of(const nlohmann::json& v) { return v.is_number() ? v.get<double>() : NAN; }

// A datablock field: the number, or NaN (which gnuplot leaves out).
std::string cell(double v) { return std::isfinite(v) ? io::format_digits(v, 8) : std::string("NaN"); }

std::string output_label(const std::string& o) {
  if (o == "held") return "held (1 if the grasp held, else 0)";
  const studies::SampleColumn* c = studies::find_sample_column(o);
  return c && !c->unit.empty() ? o + " [" + std::string(c->unit) + "]" : o;
}

struct Layout {
  int rows, columns;
};
Layout layout(size_t panels) {
  const int columns = panels > 1 ? 2 : 1;
  return {static_cast<int>((panels + 1) / 2), columns};
}

void sobol_panel(std::ostringstream& gp, const studies::StudyDesign& d, const std::string& output,
                 const nlohmann::json& r, int panel) {
  const auto& inputs = d.sensitivity.inputs;
  struct Bar {
    std::string name;
    double s1, s1_lo, s1_hi, st, st_lo, st_hi;
    bool dummy;
  };
  std::vector<Bar> bars;
  double dummy_level = NAN;
  for (size_t k = 0; k < inputs.size(); ++k) {
    const nlohmann::json& x = r["inputs"][inputs[k].name];
    Bar b{inputs[k].name, value_of(x["S1"]), value_of(x["S1_ci"][0]), value_of(x["S1_ci"][1]),
          value_of(x["ST"]), value_of(x["ST_ci"][0]), value_of(x["ST_ci"][1]),
          static_cast<int>(k) == d.sensitivity.dummy};
    if (b.dummy) dummy_level = std::isfinite(b.st_hi) ? b.st_hi : b.st;
    bars.push_back(b);
  }
  // Sorted by S_Ti, largest first (an undefined index last).
  std::stable_sort(bars.begin(), bars.end(), [](const Bar& a, const Bar& b) {
    const double x = std::isfinite(a.st) ? a.st : -INFINITY, y = std::isfinite(b.st) ? b.st : -INFINITY;
    return x > y;
  });
  double lo = 0, hi = 0.1;
  for (const Bar& b : bars)
    for (double v : {b.s1, b.s1_lo, b.s1_hi, b.st, b.st_lo, b.st_hi})
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  const std::string block = "$sobol" + std::to_string(panel);
  gp << block << " << EOD\n";
  for (size_t k = 0; k < bars.size(); ++k) {
    const Bar& b = bars[k];
    gp << k << " \"" << b.name << (b.dummy && b.name != "dummy" ? " (dummy)" : "") << "\" " << cell(b.s1) << " " << cell(b.s1_lo) << " "
       << cell(b.s1_hi) << " " << cell(b.st) << " " << cell(b.st_lo) << " " << cell(b.st_hi) << "\n";
  }
  gp << "EOD\n";
  const std::int64_t n_used = r["n_used"].get<std::int64_t>();
  const bool defined = r["variance"].is_number() && r["variance"].get<double>() > 0;
  gp << "set title " << io::gnuplot_quoted(output_label(output) + ": " + std::to_string(n_used) + " of " +
                                           std::to_string(d.sensitivity.samples) + " base rows used" +
                                           (defined ? "" : "; no variance, so no indices"))
     << " noenhanced\n"
     << "set xrange [-0.6:" << bars.size() - 0.4 << "]\n"
     << "set yrange [" << cell(lo - 0.05 * (hi - lo)) << ":" << cell(hi + 0.08 * (hi - lo)) << "]\n"
     << "set ylabel 'index'\nset grid ytics\nset xtics rotate by -30 noenhanced\nset key top right\n"
     << "set style fill solid 0.7 border -1\n"
     << "plot " << block << " using ($1-0.19):3:(0.36):xtic(2) with boxes lc rgb '#1b9e77' title 'S_i, first order', \\\n"
     << "  " << block << " using ($1-0.19):3:4:5 with yerrorbars pt -1 lc rgb 'black' notitle, \\\n"
     << "  " << block << " using ($1+0.19):6:(0.36) with boxes lc rgb '#d95f02' title 'S_{Ti}, total', \\\n"
     << "  " << block << " using ($1+0.19):6:7:8 with yerrorbars pt -1 lc rgb 'black' title "
     << io::gnuplot_quoted(io::format_number(100 * d.sensitivity.confidence) + " % bootstrap interval");
  if (std::isfinite(dummy_level))
    gp << ", \\\n  " << cell(dummy_level) << " with lines dt 2 lw 2 lc rgb '#7570b3' title "
       << io::gnuplot_quoted("the dummy's S_{Ti} (its interval's upper end)");
  gp << "\n";
}

void morris_panel(std::ostringstream& gp, const studies::StudyDesign& d, const std::string& output,
                  const nlohmann::json& r, int panel) {
  const auto& inputs = d.sensitivity.inputs;
  const std::string block = "$morris" + std::to_string(panel);
  // The ranges from the points that have both numbers (with none, an empty panel says so).
  double x_hi = 0, y_hi = 0;
  bool any = false;
  for (const auto& in : inputs) {
    const nlohmann::json& x = r["inputs"][in.name];
    const double m = value_of(x["mu_star"]), hi = value_of(x["mu_star_ci"][1]), sd = value_of(x["sigma"]);
    if (!std::isfinite(m) || !std::isfinite(sd)) continue;
    any = true;
    x_hi = std::max({x_hi, m, std::isfinite(hi) ? hi : m});
    y_hi = std::max(y_hi, sd);
  }
  if (!(x_hi > 0)) x_hi = 1;
  if (!(y_hi > 0)) y_hi = 1;
  gp << block << " << EOD\n";
  for (size_t k = 0; k < inputs.size(); ++k) {
    const nlohmann::json& x = r["inputs"][inputs[k].name];
    gp << k << " \"" << inputs[k].name << "\" " << cell(value_of(x["mu_star"])) << " "
       << cell(value_of(x["mu_star_ci"][0])) << " " << cell(value_of(x["mu_star_ci"][1])) << " "
       << cell(value_of(x["sigma"])) << " " << (static_cast<int>(k) == d.sensitivity.dummy ? 1 : 0) << "\n";
  }
  gp << "EOD\n";
  gp << "set title " << io::gnuplot_quoted(output_label(output) + ": " + std::to_string(r["n_used"].get<std::int64_t>()) +
                                           " of " + std::to_string(d.sensitivity.samples) + " trajectories used")
     << " noenhanced\n"
     << "set xlabel " << io::gnuplot_quoted("μ* (mean |elementary effect|, per unit of the input's range)")
     << " noenhanced\nset ylabel 'σ'\n"
     << "set grid\nset key bottom right\nset xtics norotate\n"
     << "set xrange [0:" << cell(1.25 * x_hi) << "]\nset yrange [0:" << cell(1.15 * y_hi) << "]\n"
     << (any ? "" : "set label 1 'fewer than two trajectories with every value: no sigma' at graph 0.5, 0.5 center\n")
     << "plot " << block << " using 3:6:4:5 with xerrorbars pt 7 ps 1.2 lc rgb '#1b9e77' title "
     << io::gnuplot_quoted("input, with its μ* interval") << ", \\\n"
     << "  " << block << " using ($7 > 0 ? $3 : NaN):6 with points pt 7 ps 1.6 lc rgb 'red' title 'the dummy', \\\n"
     << "  " << block << " using 3:6:2 with labels offset char 1,0.6 left noenhanced notitle\n"
     << "unset label 1\n";
}

}  // namespace

std::string sensitivity_picture_script(const studies::StudyDesign& d, const nlohmann::json& results) {
  const auto& outputs = d.sensitivity.outputs;
  const Layout l = layout(outputs.size());
  const bool sobol = d.sensitivity.method == studies::SensitivityMethod::sobol;
  std::ostringstream gp;
  gp << "set terminal pngcairo size " << 650 * l.columns << "," << 460 * l.rows << " font 'Sans,10'\n"
     << "set output image\n"
     << "set multiplot layout " << l.rows << "," << l.columns << " title "
     << io::gnuplot_quoted("softpinch study " + d.name + ": " +
                           (sobol ? "Sobol' indices, " + std::to_string(d.sensitivity.runs()) + " runs"
                                  : "Morris screening, " + std::to_string(d.sensitivity.samples) + " trajectories on " +
                                        std::to_string(d.sensitivity.levels) + " levels"))
     << " noenhanced\n";
  for (size_t o = 0; o < outputs.size(); ++o) {
    const nlohmann::json& r = results["outputs"][outputs[o]];
    if (sobol) sobol_panel(gp, d, outputs[o], r, static_cast<int>(o));
    else morris_panel(gp, d, outputs[o], r, static_cast<int>(o));
  }
  gp << "unset multiplot\n";
  return gp.str();
}

void stage_sensitivity_outputs(const studies::StudyDesign& d, const fs::path& dir, io::OutputSet& out, bool draw,
                               StudyMaps& maps) {
  const nlohmann::json results = studies::sensitivity_results(d, dir / "samples.csv");
  studies::stage_sensitivity_files(d, results, dir, out);
  maps.written.push_back(dir / "sensitivity.json");
  maps.written.push_back(dir / "sensitivity.csv");
  if (!draw) return;
  const io::PlotResult r = io::draw_picture(out, dir / "sensitivity.gp",
                                            "# softpinch study " + d.name + ": its sensitivity indices per output.\n",
                                            {}, dir / "sensitivity.png", sensitivity_picture_script(d, results));
  maps.written.push_back(dir / "sensitivity.gp");
  if (r.drawn) maps.images.push_back(dir / "sensitivity.png");
  else if (maps.message.empty()) maps.message = r.message;
}

}  // namespace softpinch::app
