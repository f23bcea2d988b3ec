#include "softpinch/app/study_maps.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "softpinch/io/input_text.hpp"
#include "softpinch/io/output_file.hpp"
#include "softpinch/io/gnuplot.hpp"
#include "softpinch/studies/statistics.hpp"
#include "softpinch/studies/sample_columns.hpp"
#include "softpinch/studies/study_run.hpp"
#include "softpinch/studies/study_sample.hpp"

namespace softpinch::app {

namespace fs = std::filesystem;

namespace {

// A CSV number: shortest round-trip text, empty for none (NaN) or non-finite.
std::string num(double v) { return std::isfinite(v) ? io::format_number(v) : std::string(); }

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
    char buf[48];
    std::snprintf(buf, sizeof buf, "%.3g", ax.values[k]);
    out += (out.size() > 1 ? ", " : "") + io::gnuplot_quoted(buf) + " " + std::to_string(k);
  }
  return out + ")";
}

struct Cell {
  long samples = 0, with_metric = 0, held = 0, stable = 0, failed = 0, unstable = 0;
  double metric_sum = 0;
};

}  // namespace

StudyMaps write_study_maps(const studies::StudyDesign& d, const fs::path& dir, bool draw) {
  StudyMaps maps;
  const fs::path samples = dir / "samples.csv";
  std::ifstream in(samples);
  std::string line;
  if (!std::getline(in, line) || line != studies::samples_csv_header(d))
    throw studies::StudyError(samples.string() + ": missing, or not the samples of this design; run the study first");
  const std::vector<std::string> header = studies::split_csv_line(line);
  auto column = [&](const std::string& name) {
    return static_cast<int>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const int c_metric = column(d.maps.metric), c_status = column("status");
  const int c_verdict = d.evaluate.stability ? column("verdict") : -1;
  if (c_metric >= static_cast<int>(header.size()))
    throw studies::StudyError("[maps] metric = \"" + d.maps.metric + "\": not a column of this study's samples.csv" +
                     (d.evaluate.stability ? "" : " (stability columns need [evaluate] stability = true)"));
  std::vector<Cell> cells(static_cast<size_t>(d.grid_points()));
  long rows = 0;
  while (std::getline(in, line)) {
    const std::vector<std::string> f = studies::split_csv_line(line);
    if (f.size() != header.size()) continue;
    const std::int64_t i = std::stoll(f[0]);
    Cell& c = cells[static_cast<size_t>(i / d.replicates)];
    ++rows;
    ++c.samples;
    const bool held = f[c_status] == "held";
    c.held += held;
    c.failed += !held;
    if (c_verdict >= 0) {
      c.stable += held && f[c_verdict] == "stable_on_family";
      c.unstable += f[c_verdict] == "unstable";
    }
    if (!f[c_metric].empty()) {
      c.metric_sum += std::stod(f[c_metric]);
      ++c.with_metric;
    }
  }
  if (rows != d.sample_count())
    throw studies::StudyError(samples.string() + " holds " + std::to_string(rows) + " of " + std::to_string(d.sample_count()) +
                     " samples; finish the study (run it again) before drawing its maps");

  struct Picture {
    fs::path script;
    std::string comment;
    bool uses_map;  // reads map.csv (as the gnuplot variable mapdata)
    fs::path image;
    std::string body;
  };
  io::OutputSet out;
  io::AtomicFile* map_file = nullptr;
  std::vector<Picture> pictures;
  const std::string title = "softpinch study " + d.name;
  const std::string metric = d.maps.metric;
  const bool random = !d.random.empty();
  const fs::path map_csv = dir / "map.csv";

  if (!d.axes.empty()) {
    io::AtomicFile& csv = out.add(map_csv);
    map_file = &csv;
    std::string h = "grid_point";
    for (size_t a = 0; a < d.axes.size(); ++a) h += ",i" + std::to_string(a);
    for (const auto& ax : d.axes) h += "," + ax.name;
    h += ",samples," + metric + "_mean,held_fraction,held_wilson95_low,held_wilson95_high,stable_fraction,"
         "stable_wilson95_low,stable_wilson95_high,failed,unstable";
    csv << h << "\n";
    for (std::int64_t g = 0; g < d.grid_points(); ++g) {
      const Cell& c = cells[static_cast<size_t>(g)];
      std::string row = std::to_string(g);
      std::int64_t rest = g;
      std::vector<std::int64_t> idx(d.axes.size());
      for (size_t a = d.axes.size(); a-- > 0;) {
        idx[a] = rest % static_cast<std::int64_t>(d.axes[a].values.size());
        rest /= static_cast<std::int64_t>(d.axes[a].values.size());
      }
      auto field = [&row](const std::string& v) {
        row += ',';
        row += v;
      };
      for (auto k : idx) field(std::to_string(k));
      for (double v : studies::grid_values(d, g)) field(num(v));
      const studies::Proportion held = studies::proportion(c.held, c.samples), stable = studies::proportion(c.stable, c.samples);
      field(std::to_string(c.samples));
      field(c.with_metric ? num(c.metric_sum / static_cast<double>(c.with_metric)) : std::string());
      for (double v : {held.fraction, held.wilson_low, held.wilson_high}) field(num(v));
      for (double v : {stable.fraction, stable.wilson_low, stable.wilson_high})
        field(d.evaluate.stability ? num(v) : std::string());
      field(std::to_string(c.failed));
      field(std::to_string(c.unstable));
      csv << row << "\n";
    }
    maps.written.push_back(map_csv);

    std::ostringstream gp;
    gp << "set terminal pngcairo size 1100,800 font 'Sans,11'\nset output image\n"
       << "set datafile separator ','\nf = mapdata\n";
    if (d.axes.size() >= 2) {
      const studies::GridAxis& ax = d.axes[0];
      const studies::GridAxis& ay = d.axes[1];
      // A metric spanning decades (a damping ratio from 1e-5 to 30, a spin rate from 1e-11
      // to 20) is coloured by log10 of its magnitude; its sign shows in the markers.
      double lo = INFINITY, hi = 0;
      for (const Cell& c : cells)
        if (c.with_metric) {
          const double m = std::abs(c.metric_sum / static_cast<double>(c.with_metric));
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
         << "plot f using 'i0':'i1':" << cell_value << " with image notitle, \\\n"
         << "  f using 'i0':(column('failed') > 0 ? column('i1') : 1/0) with points pt 2 ps 1.6 lc rgb 'black' "
            "title 'some samples not held (grasp failed)'"
         << (d.evaluate.stability ? ", \\\n  f using 'i0':(column('unstable') > 0 ? column('i1') : 1/0) with points "
                                    "pt 6 ps 2 lw 2 lc rgb 'black' title 'linearisation unstable'"
                                  : "")
         << "\n";
    } else {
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
         << io::gnuplot_quoted(metric + (random ? " (mean)" : "")) << " noenhanced, \\\n"
         << "  f using " << x << ":(column('failed') > 0 ? column('" << metric
         << "_mean') : 1/0) with points pt 2 ps 2 lc rgb 'red' title 'some samples not held'";
      if (d.evaluate.stability)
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
    pictures.push_back({dir / "map.gp", "# " + title + ": " + metric + " per grid point.\n", true, dir / "map.png",
                        gp.str()});

    if (random && d.axes.size() >= 2) {
      std::ostringstream b;
      const studies::GridAxis& ax = d.axes[0];
      const studies::GridAxis& ay = d.axes[1];
      b << "set terminal pngcairo size 1100,800 font 'Sans,11'\nset output image\n"
        << "set datafile separator ','\nf = mapdata\n"
        << "set title " << io::gnuplot_quoted(title + ": fraction " + (d.evaluate.stability ? "held at a stable equilibrium" : "held") +
                              " of each cell's " + std::to_string(d.replicates) + " samples")
        << " noenhanced\n"
        << "set xlabel " << io::gnuplot_quoted(label(ax.name)) << " noenhanced\nset ylabel " << io::gnuplot_quoted(label(ay.name)) << " noenhanced\n"
        << "set xtics " << tics(ax) << "\nset ytics " << tics(ay) << "\nset cbrange [0:1]\nset cblabel 'fraction'\n"
        << "set xrange [-0.5:" << ax.values.size() - 0.5 << "]\nset yrange [-0.5:" << ay.values.size() - 0.5 << "]\n"
        << "plot f using 'i0':'i1':'" << (d.evaluate.stability ? "stable_fraction" : "held_fraction")
        << "' with image notitle\n";
      pictures.push_back({dir / "basin.gp", "# " + title + ": basin-stability fraction per grid point.\n", true,
                          dir / "basin.png", b.str()});
    }
  }

  if (random) {
    std::vector<std::string> xy = d.maps.scatter;
    if (xy.empty()) {
      const auto names = d.input_names();
      if (names.size() >= 2) xy = {names[names.size() - d.random.size()],
                                   d.random.size() >= 2 ? names[names.size() - d.random.size() + 1] : names[0]};
      else xy = {names[0], metric};
    }
    std::ostringstream s;
    s << "set terminal pngcairo size 1100,800 font 'Sans,11'\nset output image\n"
      << "set datafile separator ','\nf = " << io::gnuplot_quoted(samples.string()) << "\n"
      << "set title " << io::gnuplot_quoted(title + ": each sample, coloured by outcome") << " noenhanced\n"
      << "set xlabel " << io::gnuplot_quoted(label(xy[0])) << " noenhanced\nset ylabel " << io::gnuplot_quoted(label(xy[1])) << " noenhanced\n"
      << "set grid\nset key outside right\n"
      << "outcome(s, v) = strcol('status') eq s ? v : 1/0\n";
    const std::vector<std::pair<std::string, std::string>> outcomes = {
        {"held", "#1b9e77"},     {"contact_lost", "#d95f02"}, {"tip_crushed", "#7570b3"},
        {"off_face", "#e7298a"}, {"past_rim", "#e6ab02"},     {"failed", "#000000"}};
    s << "plot ";
    for (size_t k = 0; k < outcomes.size(); ++k)
      s << (k ? ", \\\n  " : "") << "f using '" << xy[0] << "':(outcome('" << outcomes[k].first << "', column('"
        << xy[1] << "'))) with points pt 7 ps 0.6 lc rgb '" << outcomes[k].second << "' title '"
        << outcomes[k].first << "' noenhanced";
    if (d.evaluate.stability)
      s << ", \\\n  f using '" << xy[0] << "':(strcol('verdict') eq 'unstable' ? column('" << xy[1]
        << "') : 1/0) with points pt 6 ps 1.2 lc rgb 'black' title 'unstable'";
    s << "\n";
    pictures.push_back({dir / "scatter.gp",
                        "# " + title + ": samples over " + xy[0] + " and " + xy[1] + ", by outcome.\n", false,
                        dir / "scatter.png", s.str()});
  }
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
