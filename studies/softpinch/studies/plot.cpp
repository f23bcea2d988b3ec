#include "softpinch/studies/plot.hpp"

#include <cstdlib>
#include <fstream>
#include <sstream>

namespace softpinch::studies {

namespace {
std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}
std::string gp_quote(const std::string& s) {
  std::string q = "\"";
  for (char c : s) q += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
  return q + "\"";
}
}  // namespace

bool run_gnuplot(const std::filesystem::path& script, std::string& message) {
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) {
    message = "gnuplot not found (apt-get install gnuplot-nox); run `gnuplot " + script.string() + "` later";
    return false;
  }
  const std::string cmd = "gnuplot " + shell_quote(script.string()) + " 2>&1";
  if (std::system(cmd.c_str()) != 0) {
    message = "gnuplot failed on " + script.string();
    return false;
  }
  return true;
}

PlotResult plot_transients(const std::filesystem::path& csv, const std::filesystem::path& out_dir, double dxd1,
                           double dxd2, double mass, const std::string& title) {
  PlotResult r{false, out_dir / "transients.gp", out_dir / "transients.png", ""};
  std::ostringstream gp;
  gp << "# Transient responses (like the paper's Fig. 5). Run: gnuplot transients.gp\n"
     << "set terminal pngcairo size 1500,900 font 'Sans,10'\n"
     << "set output " << gp_quote(r.image.string()) << "\n"
     << "set datafile separator ','\n"
     << "set key autotitle columnhead noenhanced\n"
     << "f = " << gp_quote(csv.string()) << "\n"
     << "set multiplot layout 2,3 title " << gp_quote(title) << " noenhanced\n"
     << "set grid\nset xlabel 't [s]'\nset key top right\n"
     << "set offsets 0, 0, graph 0.05, graph 0.05  # reference lines clear of the border\n"
     << "set ylabel '[mm]'\nset title 'contact differences'\n"
     << "plot f using 't':(1e3*column('dY')) with lines lw 2 title 'Y1 - Y2', "
        "f using 't':(1e3*column('dZ')) with lines lw 2 title 'Z1 - Z2'\n"
     << "set title 'tip compressions'\n"
     << "plot f using 't':(1e3*column('dx1')) with lines lw 2 title 'dx1', "
        "f using 't':(1e3*column('dx2')) with lines lw 2 title 'dx2', "
     << 1e3 * dxd1 << " with lines dt 2 lc rgb 'black' title 'dx_d1', " << 1e3 * dxd2
     << " with lines dt 3 lc rgb 'gray40' title 'dx_d2'\n"
     << "set ylabel '[rad/s]'\nset title 'spin rate e_x^T omega_s'\n"
     << "plot f using 't':'spin_rate' with lines lw 2 title 'spin rate'\n"
     << "set ylabel '[kg]'\nset title 'mass estimate'\n"
     << "plot f using 't':'M_hat' with lines lw 2 title 'M_hat', " << mass
     << " with lines dt 2 lc rgb 'black' title 'M'\n"
     << "set ylabel '[J]'\nset title 'energy E and the paper''s dP + W'\n"
     << "plot f using 't':'E' with lines lw 2 title 'E', f using 't':'paper_dP_W' with lines lw 2 title 'dP + W'\n"
     << "set ylabel '[deg]'\nset title 'contact angles from the link axes'\n"
     << "plot f using 't':'rim1_deg' with lines lw 2 title 'finger 1', "
        "f using 't':'rim2_deg' with lines lw 2 title 'finger 2', 90 with lines dt 2 lc rgb 'red' title 'rim'\n"
     << "unset multiplot\n";
  {
    std::ofstream out(r.script);
    out << gp.str();
  }
  r.drawn = run_gnuplot(r.script, r.message);
  return r;
}

}  // namespace softpinch::studies
