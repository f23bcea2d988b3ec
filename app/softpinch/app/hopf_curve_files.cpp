#include "softpinch/app/hopf_curve_files.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "softpinch/io/gnuplot.hpp"
#include "softpinch/io/number_format.hpp"
#include "softpinch/io/output_file.hpp"
#include "softpinch/io/output_folder.hpp"
#include "softpinch/studies/study_design.hpp"

namespace softpinch::app {

namespace fs = std::filesystem;

namespace {

using analysis::DampingHopf;
using analysis::HopfStatus;

// A CSV number: shortest round-trip text, empty for none (NaN) or non-finite.
std::string num(double v) { return io::format_or_empty(v); }  // an empty field where none applies

// Cell edges of an axis: half-way between neighbours (geometrically on a log axis), the ends
// mirrored.
std::vector<double> edges(const std::vector<double>& v, bool log_axis) {
  std::vector<double> e(v.size() + 1);
  const size_t n = v.size();
  auto mid = [&](double a, double b) { return log_axis ? std::sqrt(a * b) : 0.5 * (a + b); };
  auto mirror = [&](double end, double inner) { return log_axis ? end * end / inner : 2 * end - inner; };
  if (n == 1) {
    e[0] = log_axis ? v[0] / std::sqrt(10.0) : v[0] - 0.5 * std::max(std::abs(v[0]), 1e-300);
    e[1] = log_axis ? v[0] * std::sqrt(10.0) : v[0] + 0.5 * std::max(std::abs(v[0]), 1e-300);
    return e;
  }
  for (size_t i = 1; i < n; ++i) e[i] = mid(v[i - 1], v[i]);
  e[0] = mirror(v[0], e[1]);
  e[n] = mirror(v[n - 1], e[n - 1]);
  return e;
}

// PARAMETER with its unit, for an axis label.
std::string axis_label(const std::string& parameter) {
  const io::Setting* st = io::find_setting(parameter == "k" ? "k1" : parameter);
  const std::string name = parameter == "k" ? "k = k1 = k2" : parameter;
  return st && !st->unit.empty() ? name + " [" + std::string(st->unit) + "]" : name;
}

// Decade tics from LOW to HIGH (a log axis), as a gnuplot tic list's entries.
std::string decade_tics(double low, double high) {
  std::string out;
  for (int e = static_cast<int>(std::ceil(std::log10(low) - 1e-9)); e <= std::floor(std::log10(high) + 1e-9); ++e)
    out += (out.empty() ? "" : ", ") + io::gnuplot_quoted("1e" + std::to_string(e)) + " 1e" + std::to_string(e);
  return out;
}

std::string curve_script(const std::string& parameter, const std::string& title,
                         const std::vector<analysis::HopfCurvePoint>& curve,
                         const std::vector<analysis::HopfCurveZero>& zeros) {
  double k_lo = INFINITY, k_hi = -INFINITY;
  for (const auto& p : curve)
    if (p.parameter > 0) {
      k_lo = std::min(k_lo, p.parameter);
      k_hi = std::max(k_hi, p.parameter);
    }
  std::ostringstream g;
  g << "set terminal pngcairo size 1100,900 font 'Sans,11'\nset output image\n"
    << "set datafile separator ','\nset multiplot layout 2,1 title " << io::gnuplot_quoted(title) << " noenhanced\n"
    << "set grid\nset logscale x\nset format x '%g'\nset key top left\nset lmargin 12\nset rmargin 4\n"
    << "set xlabel " << io::gnuplot_quoted(axis_label(parameter)) << " noenhanced\n";
  if (k_lo < k_hi) g << "set xrange [" << io::format_number(k_lo / 1.1) << ":" << io::format_number(k_hi * 1.1) << "]\n";
  for (const auto& z : zeros)
    if (std::isfinite(z.parameter))
      g << "set arrow from " << io::format_number(z.parameter) << ", graph 0 to " << io::format_number(z.parameter)
        << ", graph 1 nohead dt 2 lw 2 lc rgb 'red'\nset label " << io::gnuplot_quoted(" c_phi* = 0") << " at "
        << io::format_number(z.parameter) << ", graph 0.92 textcolor rgb 'red' noenhanced\n";
  g << "set logscale y\nset format y '%.0e'\n"
    << "set ylabel 'c_phi* [N m s] (spin mode on the imaginary axis)' noenhanced\n"
    << "plot curve using 1:(strcol(2) eq 'located' ? $3 : 1/0) with linespoints pt 7 lw 2 "
       "title 'c_phi*: the spin grows below, decays above' noenhanced\n"
    << "unset logscale y\nset format y '%g'\nset ylabel 'Re lambda_spin at c_phi = 0 [1/s]' noenhanced\n"
    << "plot curve using 1:6 with linespoints pt 7 lw 2 title 'Re lambda_spin(c_phi = 0)' noenhanced, "
       "0 with lines lc rgb 'black' notitle\n"
    << "unset multiplot\n";
  return g.str();
}

// Draws (or, with draw = false, retires) one picture of the curve's files.
struct CurvePictures {
  io::OutputSet& out;
  bool draw;
  HopfCurveFiles& files;
  void operator()(const fs::path& script, const std::string& comment, const std::vector<io::PlotData>& data,
                  const fs::path& image, const std::string& body) const {
    if (!draw) {
      io::retire_picture(out, script, image);
      return;
    }
    const io::PlotResult r = io::draw_picture(out, script, comment, data, image, body);
    files.written.push_back(script);
    if (r.drawn) files.images.push_back(image);
    else if (files.message.empty()) files.message = r.message;
  }
};

// hopf_over_study.csv and its picture: the study's cells on true axes, log in the stiffness
// (when its values are positive and log-spaced, as in stiffness_damping_map) and in c_φ,
// whose 0 row becomes a band one decade below everything else; the curve over them.
void stage_over_study(io::OutputSet& out, const fs::path& dir, const std::string& parameter,
                      const std::vector<analysis::HopfCurvePoint>& curve, const StudyMapGrid& grid,
                      const fs::path& study, io::AtomicFile& csv, const std::string& title,
                      const CurvePictures& picture, HopfCurveFiles& files) {
  std::vector<double> positive;
  for (double c : grid.damping)
    if (c > 0) positive.push_back(c);
  std::sort(positive.begin(), positive.end());
  double lowest = positive.empty() ? 1e-8 : positive.front();
  for (const auto& p : curve)
    if (p.hopf.status == HopfStatus::located && p.hopf.c_star > 0) lowest = std::min(lowest, p.hopf.c_star);
  const std::vector<double> c_edges = edges(positive.empty() ? std::vector<double>{lowest} : positive, true);
  const double band_top = std::min(c_edges.front(), lowest / std::sqrt(10.0));
  const double band_bottom = band_top / 10, band_centre = band_top / std::sqrt(10.0);
  std::vector<double> ks = grid.stiffness;
  std::sort(ks.begin(), ks.end());
  const std::vector<double> k_edges = edges(ks, true);

  double lo = INFINITY, hi = 0;
  for (const auto& c : grid.cells)
    if (std::isfinite(c.value) && c.value != 0) {
      lo = std::min(lo, std::abs(c.value));
      hi = std::max(hi, std::abs(c.value));
    }
  const bool log_colour = lo < INFINITY && hi / lo > 1e3;

  io::AtomicFile& cells = out.add(dir / "hopf_over_study.csv");
  cells << parameter << ",c_phi,x_low,x_high,y,y_low,y_high," << grid.metric << "_mean,colour,failed,unstable\n";
  for (const auto& c : grid.cells) {
    const size_t ik = static_cast<size_t>(std::lower_bound(ks.begin(), ks.end(), c.stiffness) - ks.begin());
    double y, y_lo, y_hi;
    if (c.damping > 0) {
      const size_t ic =
          static_cast<size_t>(std::lower_bound(positive.begin(), positive.end(), c.damping) - positive.begin());
      y = c.damping;
      y_lo = c_edges[ic];
      y_hi = c_edges[ic + 1];
    } else {
      y = band_centre;
      y_lo = band_bottom;
      y_hi = band_top;
    }
    const double colour =
        !std::isfinite(c.value) ? NAN : log_colour ? (c.value != 0 ? std::log10(std::abs(c.value)) : NAN) : c.value;
    cells << num(c.stiffness) << "," << num(c.damping) << "," << num(k_edges[ik]) << "," << num(k_edges[ik + 1])
          << "," << num(y) << "," << num(y_lo) << "," << num(y_hi) << "," << num(c.value) << "," << num(colour)
          << "," << std::to_string(c.failed) << "," << std::to_string(c.unstable) << "\n";
  }
  files.written.push_back(dir / "hopf_over_study.csv");

  const std::string decades = decade_tics(band_top * 1.01, c_edges.back());
  std::ostringstream g;
  g << "set terminal pngcairo size 1200,850 font 'Sans,11'\nset output image\nset datafile separator ','\n"
    << "set title " << io::gnuplot_quoted(title + " over study " + grid.study + " (" + grid.metric + ")")
    << " noenhanced\n"
    << "set logscale xy\nset format x '%g'\nset format y '%.0e'\n"
    << "set xrange [" << io::format_number(k_edges.front()) << ":" << io::format_number(k_edges.back()) << "]\n"
    << "set yrange [" << io::format_number(band_bottom) << ":" << io::format_number(c_edges.back()) << "]\n"
    << "set xlabel " << io::gnuplot_quoted(axis_label(parameter)) << " noenhanced\n"
    << "set ylabel 'c_phi [N m s] (bottom band: the study''s c_phi = 0 row)' noenhanced\n"
    << "set ytics (" << (decades.empty() ? "" : decades + ", ") << "'0' " << io::format_number(band_centre) << ")\n"
    << "set arrow from graph 0, first " << io::format_number(band_top) << " to graph 1, first "
    << io::format_number(band_top) << " nohead lw 1 dt 2 lc rgb 'black'\n"
    << "set cblabel " << io::gnuplot_quoted(log_colour ? "log10 |" + grid.metric + "|" : grid.metric) << " noenhanced\n"
    << "set palette rgb 33,13,10\nset key outside bottom center horizontal\n"
    << "plot cells using (sqrt($3*$4)):5:3:4:6:7:9 with boxxyerror fs solid 1.0 noborder lc palette notitle, \\\n"
    << "  cells using (sqrt($3*$4)):($10 > 0 ? $5 : 1/0) with points pt 2 ps 1.6 lc rgb 'black' "
       "title 'some samples not held', \\\n"
    << "  cells using (sqrt($3*$4)):($11 > 0 ? $5 : 1/0) with points pt 6 ps 2 lw 2 lc rgb 'black' "
       "title 'linearisation unstable', \\\n"
    << "  curve using 1:(strcol(2) eq 'located' ? $3 : 1/0) with linespoints pt 7 ps 1 lw 3 lc rgb 'black' "
       "title 'c_phi* (Hopf curve)' noenhanced, \\\n"
    << "  curve using 1:(strcol(2) eq 'spin_stable_without_damping' ? " << io::format_number(band_centre)
    << " : 1/0) with points pt 9 ps 1.5 lc rgb 'black' title 'spin stable at c_phi = 0' noenhanced\n";
  picture(dir / "hopf_over_study.gp",
          "# c_phi*(" + parameter + ") over the heat map of study " + grid.study + " (" + study.string() + ").\n",
          {{"curve", csv}, {"cells", cells}}, dir / "hopf_over_study.png", g.str());
}

}  // namespace

HopfCurveFiles stage_hopf_curve(io::OutputSet& out, const fs::path& dir, const std::string& parameter,
                                const std::vector<analysis::HopfCurvePoint>& curve,
                                const std::vector<analysis::HopfCurveZero>& zeros,
                                const std::optional<fs::path>& study, bool draw, const std::string& title) {
  // Every input is checked before anything is written.
  std::optional<StudyMapGrid> grid;
  if (study) grid = read_stiffness_damping_map(*study, parameter);
  else if (parameter.empty())
    throw studies::StudyError("curve parameter: empty; allowed is the branch parameter's name (k, k1, k2, ...)");
  const io::OutputFolder folder(dir);

  HopfCurveFiles files;
  io::AtomicFile& csv = out.add(dir / "hopf_curve.csv");
  csv << parameter
      << ",status,c_phi_star,frequency_hz,dre_dc,re_at_zero,im_at_zero,spin_share,relative_precision,"
         "rounding_floor,iterations,affinity_error\n";
  for (const auto& p : curve) {
    const DampingHopf& h = p.hopf;
    const bool located = h.status == HopfStatus::located;
    csv << num(p.parameter) << "," << analysis::hopf_status_name(h.status) << "," << (located ? num(h.c_star) : "")
        << "," << num(h.frequency_hz) << "," << num(h.re_derivative) << "," << num(h.re_at_zero) << ","
        << num(h.im_at_zero) << "," << num(h.spin_share) << "," << num(h.relative_precision) << ","
        << num(h.rounding_floor) << "," << std::to_string(h.iterations) << "," << num(h.affinity_error) << "\n";
  }
  files.written.push_back(dir / "hopf_curve.csv");
  io::AtomicFile& zcsv = out.add(dir / "hopf_curve_zeros.csv");
  zcsv << parameter << ",low,high,refined,iterations,re_low,re_high," << parameter << "_error,located\n";
  for (const auto& z : zeros)
    zcsv << num(z.parameter) << "," << num(z.low) << "," << num(z.high) << "," << (z.refined ? "true" : "false") << ","
         << std::to_string(z.iterations) << "," << num(z.re_low) << "," << num(z.re_high) << "," << num(z.error) << ","
         << (z.located ? "true" : "false") << "\n";
  files.written.push_back(dir / "hopf_curve_zeros.csv");

  const CurvePictures picture{out, draw, files};
  picture(dir / "hopf_curve.gp", "# c_phi*(" + parameter + ") along a branch of equilibria.\n", {{"curve", csv}},
          dir / "hopf_curve.png", curve_script(parameter, title, curve, zeros));

  if (grid) {
    stage_over_study(out, dir, parameter, curve, *grid, *study, csv, title, picture, files);
  } else {  // an earlier run's picture over a study is not this run's
    out.retire(dir / "hopf_over_study.csv");
    io::retire_picture(out, dir / "hopf_over_study.gp", dir / "hopf_over_study.png");
  }
  return files;
}

HopfCurveFiles write_hopf_curve(const fs::path& dir, const std::string& parameter,
                                const std::vector<analysis::HopfCurvePoint>& curve,
                                const std::vector<analysis::HopfCurveZero>& zeros,
                                const std::optional<fs::path>& study, bool draw, const std::string& title) {
  io::OutputSet out;
  HopfCurveFiles files = stage_hopf_curve(out, dir, parameter, curve, zeros, study, draw, title);
  out.commit();
  return files;
}

}  // namespace softpinch::app
