#include "softpinch/app/study_maps.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include "softpinch/app/sensitivity_pictures.hpp"
#include "softpinch/io/input_text.hpp"
#include "softpinch/io/number_format.hpp"
#include "softpinch/io/output_file.hpp"
#include "softpinch/io/output_folder.hpp"
#include "softpinch/io/gnuplot.hpp"
#include "softpinch/studies/sample_columns.hpp"
#include "softpinch/studies/study_map_data.hpp"
#include "softpinch/studies/study_sample.hpp"

namespace softpinch::app {

namespace fs = std::filesystem;

namespace {

std::string unit_of(const std::string& name) {
  if (const studies::SampleColumn* c = studies::find_sample_column(name)) return std::string(c->unit);
  if (const io::Setting* st = io::find_setting(name)) return std::string(st->unit);
  return "";
}

std::string label(const std::string& name) {
  const std::string u = unit_of(name);
  return u.empty() ? name : name + " [" + u + "]";
}

// Tick labels at the cell indices of an axis: at most ~10 labelled.
std::string tics(const studies::GridAxis& ax) {
  const size_t n = ax.values.size();
  const size_t every = std::max<size_t>(1, (n + 9) / 10);
  std::string out = "(";
  for (size_t k = 0; k < n; ++k) {
    if (k % every != 0 && k + 1 != n) continue;
    out += (out.size() > 1 ? ", " : "") + io::gnuplot_quoted(io::format_digits(ax.values[k], 3)) + " " +
           std::to_string(k);
  }
  return out + ")";
}

struct Picture {
  std::filesystem::path script;
  std::string comment;
  bool uses_map;  // reads map.csv (as the gnuplot variable mapdata)
  std::filesystem::path image;
  std::string body;
};

const char* kTerminal = "set terminal pngcairo size 1100,800 font 'Sans,11'\nset output image\n";

// Which markers a picture needs: a key entry for failures or instability that no cell has
// would tell the reader that some samples failed.
struct Markers {
  bool failed = false, unstable = false;
};
Markers markers_of(const studies::StudyDesign& d, const std::vector<studies::MapCell>& cells) {
  Markers m;
  for (const studies::MapCell& c : cells) {
    m.failed = m.failed || c.failed > 0;
    m.unstable = m.unstable || (d.evaluate.stability && c.unstable > 0);
  }
  return m;
}

// Two or more axes: a heat map of the metric over the first two, failures and instability marked.
void heat_map_script(std::ostringstream& gp, const studies::StudyDesign& d, const std::vector<studies::MapCell>& cells,
                     const std::string& title, const std::string& metric, bool random) {
  const Markers marks = markers_of(d, cells);
  const studies::GridAxis& ax = d.axes[0];
  const studies::GridAxis& ay = d.axes[1];
  // A metric spanning decades (a damping ratio from 1e-5 to 30, a spin rate from 1e-11
  // to 20) is coloured by log10 of its magnitude; its sign shows in the markers.
  double lo = INFINITY, hi = 0;
  for (const studies::MapCell& c : cells)
    if (c.with_metric) {
      const double m = std::abs(c.metric_mean());
      if (m > 0) lo = std::min(lo, m);
      hi = std::max(hi, m);
    }
  const bool log_cb = lo < INFINITY && hi / lo > 1e3;
  const std::string col = "'" + metric + "_mean'";
  const std::string cell_value = "(strcol(" + col + ") eq '' ? NaN : " +
                                 (log_cb ? "abs(column(" + col + "))" : "column(" + col + ")") + ")";
  gp << "set title " << io::gnuplot_quoted(title + ": " + metric + (d.axes.size() > 2 ? " (first two axes; others pooled)" : "") +
                           (random ? " (mean over each cell's samples)" : ""))
     << " noenhanced\n"
     << "set xlabel " << io::gnuplot_quoted(label(ax.name) + (ax.scale == studies::AxisScale::log ? ", log spacing" : "")) << " noenhanced\n"
     << "set ylabel " << io::gnuplot_quoted(label(ay.name) + (ay.scale == studies::AxisScale::log ? ", log spacing" : "")) << " noenhanced\n"
     << "set cblabel " << io::gnuplot_quoted((log_cb ? "|" + metric + "| (log scale)" : metric) +
                                         (unit_of(metric).empty() ? "" : " [" + unit_of(metric) + "]"))
     << " noenhanced\n"
     << "set xtics " << tics(ax) << "\nset ytics " << tics(ay) << "\n"
     << "set xrange [-0.5:" << ax.values.size() - 0.5 << "]\nset yrange [-0.5:" << ay.values.size() - 0.5 << "]\n"
     << "set palette rgb 33,13,10\n" << (log_cb ? "set logscale cb\nset format cb '%.0e'\n" : "")
     << "set key outside bottom center horizontal\n"
     << "plot f using 'i0':'i1':" << cell_value << " with image notitle"
     << (marks.failed ? ", \\\n  f using 'i0':(column('failed') > 0 ? column('i1') : 1/0) with points pt 2 ps 1.6 "
                        "lc rgb 'black' title 'some samples not held (grasp failed)'"
                      : "")
     << (marks.unstable ? ", \\\n  f using 'i0':(column('unstable') > 0 ? column('i1') : 1/0) with points "
                          "pt 6 ps 2 lw 2 lc rgb 'black' title 'linearisation unstable'"
                        : "")
     << "\n";
}

// One axis: the metric along it and, with random inputs, the basin fraction with its interval.
void curves_script(std::ostringstream& gp, const studies::StudyDesign& d, const std::vector<studies::MapCell>& cells,
                   const std::string& title, const std::string& metric, bool random) {
  const Markers marks = markers_of(d, cells);
  const studies::GridAxis& ax = d.axes[0];
  const bool has_zero = std::any_of(ax.values.begin(), ax.values.end(), [](double v) { return v <= 0; });
  const bool true_log = ax.scale == studies::AxisScale::log && !has_zero;
  const bool cells_axis = ax.scale == studies::AxisScale::log && has_zero;  // 0 beside a log range
  const std::string x = cells_axis ? "'i0'" : "'" + ax.name + "'";
  gp << "set multiplot layout " << (random ? 2 : 1) << ",1 title " << io::gnuplot_quoted(title) << " noenhanced\n"
     << "set grid\nset xlabel " << io::gnuplot_quoted(label(ax.name) + (cells_axis ? ", log spacing" : "")) << " noenhanced\n"
     << (true_log ? "set logscale x\nset format x '%g'\n" : "") << (cells_axis ? "set xtics " + tics(ax) + "\n" : "")
     << "set ylabel " << io::gnuplot_quoted(label(metric)) << " noenhanced\nset key top left\n"
     << "plot f using " << x << ":'" << metric << "_mean' with linespoints pt 7 lw 2 title "
     << io::gnuplot_quoted(metric + (random ? " (mean)" : "")) << " noenhanced";
  if (marks.failed)
    gp << ", \\\n  f using " << x << ":(column('failed') > 0 ? column('" << metric
       << "_mean') : 1/0) with points pt 2 ps 2 lc rgb 'red' title 'some samples not held'";
  if (marks.unstable)
    gp << ", \\\n  f using " << x << ":(column('unstable') > 0 ? column('" << metric
       << "_mean') : 1/0) with points pt 6 ps 2 lc rgb 'black' title 'unstable'";
  gp << "\n";
  if (random) {
    gp << "set ylabel 'basin fraction'\nset yrange [0:1.05]\n"
       << "plot f using " << x << ":'held_fraction':'held_wilson95_low':'held_wilson95_high' with yerrorlines "
          "pt 7 lw 2 title 'held (95 % Wilson interval)'";
    if (d.evaluate.stability)
      gp << ", \\\n  f using " << x << ":'stable_fraction':'stable_wilson95_low':'stable_wilson95_high' "
            "with yerrorlines pt 5 lw 2 title 'held at a stable equilibrium'";
    gp << "\n";
  }
  gp << "unset multiplot\n";
}

// Random inputs and two axes: the basin fraction per cell.
std::string basin_script(const studies::StudyDesign& d, const std::string& title) {
  std::ostringstream b;
  const studies::GridAxis& ax = d.axes[0];
  const studies::GridAxis& ay = d.axes[1];
  b << kTerminal << "set datafile separator ','\nf = mapdata\n"
    << "set title " << io::gnuplot_quoted(title + ": fraction " + (d.evaluate.stability ? "held at a stable equilibrium" : "held") +
                          " of each cell's " + std::to_string(d.replicates) + " samples")
    << " noenhanced\n"
    << "set xlabel " << io::gnuplot_quoted(label(ax.name)) << " noenhanced\nset ylabel " << io::gnuplot_quoted(label(ay.name)) << " noenhanced\n"
    << "set xtics " << tics(ax) << "\nset ytics " << tics(ay) << "\nset cbrange [0:1]\nset cblabel 'fraction'\n"
    << "set xrange [-0.5:" << ax.values.size() - 0.5 << "]\nset yrange [-0.5:" << ay.values.size() - 0.5 << "]\n"
    << "plot f using 'i0':'i1':'" << (d.evaluate.stability ? "stable_fraction" : "held_fraction")
    << "' with image notitle\n";
  return b.str();
}

// The two inputs a scatter shows: [maps] scatter, else the first two random inputs (or the
// input and the metric when there is one).
std::vector<std::string> scatter_inputs(const studies::StudyDesign& d, const std::string& metric) {
  std::vector<std::string> xy = d.maps.scatter;
  if (xy.empty()) {
    const auto names = d.input_names();
    if (names.size() >= 2) xy = {names[names.size() - d.random.size()],
                                 d.random.size() >= 2 ? names[names.size() - d.random.size() + 1] : names[0]};
    else xy = {names[0], metric};
  }
  return xy;
}

// Random designs: each sample over two inputs, coloured by outcome; the key names the
// outcomes that occur (STATUSES) and no others.
std::string scatter_script(const fs::path& samples, const std::vector<std::string>& xy,
                           const std::string& title, const std::set<std::string>& statuses, const Markers& marks) {
  std::ostringstream s;
  s << kTerminal << "set datafile separator ','\nf = " << io::gnuplot_quoted(samples.string()) << "\n"
    << "set title " << io::gnuplot_quoted(title + ": each sample, coloured by outcome") << " noenhanced\n"
    << "set xlabel " << io::gnuplot_quoted(label(xy[0])) << " noenhanced\nset ylabel " << io::gnuplot_quoted(label(xy[1])) << " noenhanced\n"
    << "set grid\nset key outside right\n"
    << "outcome(s, v) = strcol('status') eq s ? v : 1/0\n";
  const std::vector<std::pair<std::string, std::string>> outcomes = {
      {"held", "#1b9e77"},     {"contact_lost", "#d95f02"}, {"tip_crushed", "#7570b3"},
      {"off_face", "#e7298a"}, {"past_rim", "#e6ab02"},     {"failed", "#000000"}};
  s << "plot ";
  bool first = true;
  for (const auto& [status, colour] : outcomes) {
    if (!statuses.count(status)) continue;
    s << (first ? "" : ", \\\n  ") << "f using '" << xy[0] << "':(outcome('" << status << "', column('" << xy[1]
      << "'))) with points pt 7 ps 0.6 lc rgb '" << colour << "' title '" << status << "' noenhanced";
    first = false;
  }
  if (marks.unstable)
    s << (first ? "" : ", \\\n  ") << "f using '" << xy[0] << "':(strcol('verdict') eq 'unstable' ? column('" << xy[1]
      << "') : 1/0) with points pt 6 ps 1.2 lc rgb 'black' title 'unstable'";
  s << "\n";
  return s.str();
}

}  // namespace

StudyMaps write_study_maps(const studies::StudyDesign& d, const fs::path& dir, bool draw) {
  const io::OutputFolder folder(dir);  // one writer: not while a run of the study is under way
  StudyMaps maps;
  const fs::path samples = dir / "samples.csv";
  std::set<std::string> statuses;
  const std::vector<studies::MapCell> cells = studies::read_map_cells(d, samples, &statuses);
  const Markers marks = markers_of(d, cells);
  io::OutputSet out;
  io::AtomicFile* map_file = nullptr;
  std::vector<Picture> pictures;
  const std::string title = "softpinch study " + d.name;
  const std::string& metric = d.maps.metric;
  const bool random = !d.random.empty();
  if (!d.axes.empty()) {
    map_file = &out.add(dir / "map.csv");
    studies::write_map_csv(*map_file, d, cells);
    maps.written.push_back(dir / "map.csv");
    std::ostringstream gp;
    gp << kTerminal << "set datafile separator ','\nf = mapdata\n";
    if (d.axes.size() >= 2) heat_map_script(gp, d, cells, title, metric, random);
    else curves_script(gp, d, cells, title, metric, random);
    pictures.push_back({dir / "map.gp", "# " + title + ": " + metric + " per grid point.\n", true, dir / "map.png",
                        gp.str()});
    if (random && d.axes.size() >= 2)
      pictures.push_back({dir / "basin.gp", "# " + title + ": basin-stability fraction per grid point.\n", true,
                          dir / "basin.png", basin_script(d, title)});
  }
  if (random) {
    const std::vector<std::string> xy = scatter_inputs(d, metric);
    pictures.push_back({dir / "scatter.gp",
                        "# " + title + ": samples over " + xy[0] + " and " + xy[1] + ", by outcome.\n", false,
                        dir / "scatter.png", scatter_script(samples, xy, title, statuses, marks)});
  }
  if (d.sensitivity.active()) stage_sensitivity_outputs(d, dir, out, draw, maps);
  // A map file of an earlier run that this design (or draw = false) does not make again
  // goes, so the folder never shows a stale picture beside these tables.
  std::vector<fs::path> made;
  if (map_file) made.push_back(dir / "map.csv");
  for (const Picture& pic : pictures)
    if (draw) made.insert(made.end(), {pic.script, pic.image});
  if (d.sensitivity.active()) made.insert(made.end(), {dir / "sensitivity.json", dir / "sensitivity.csv"});
  if (d.sensitivity.active() && draw) made.insert(made.end(), {dir / "sensitivity.gp", dir / "sensitivity.png"});
  for (const char* name : {"map.csv", "map.gp", "map.png", "basin.gp", "basin.png", "scatter.gp", "scatter.png",
                           "sensitivity.json", "sensitivity.csv", "sensitivity.gp", "sensitivity.png"})
    if (std::find(made.begin(), made.end(), dir / name) == made.end()) out.retire(dir / name);
  // Every picture is staged with the tables and committed with them, or not at all.
  for (const Picture& pic : pictures) {
    if (!draw) continue;
    std::vector<io::PlotData> data;
    if (pic.uses_map) data.push_back({"mapdata", *map_file});
    const io::PlotResult r = io::draw_picture(out, pic.script, pic.comment, data, pic.image, pic.body);
    maps.written.push_back(pic.script);
    if (r.drawn) maps.images.push_back(pic.image);
    else if (maps.message.empty()) maps.message = r.message;
  }
  out.commit();
  return maps;
}

}  // namespace softpinch::app
