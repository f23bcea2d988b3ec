// Pictures drawn with gnuplot (Debian's gnuplot-nox): a script is written beside the data
// and run; without gnuplot the script stays for the user to run.
//
// A picture takes part in its command's OutputSet (output_file.hpp): the script names its
// data files and its image through gnuplot variables at its top,
//   if (!exists("data")) data = 'out/paper/trajectory.csv'
// so the kept script reads the committed files, while the drawing, before the commit, is
// told (gnuplot -e) to read the staged .partial files and to draw into IMAGE.partial. The
// PNG is renamed with the rest of the outputs, or not at all.
//
// gnuplot is started without a shell (posix_spawn), in its own process group, and waited
// for by polling: on SIGINT or SIGTERM (interrupt.hpp) the group is stopped and reaped and
// Interrupted is thrown, so no gnuplot outlives the command.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "softpinch/io/output_file.hpp"

namespace softpinch::io {

struct PlotResult {
  bool drawn;                     // the PNG is staged (it appears on commit)
  std::filesystem::path script;   // the gnuplot script written
  std::filesystem::path image;    // the PNG
  std::string message;            // why it was not drawn, if it was not
};

// A data file of a picture: the gnuplot variable that names it, and its staged file.
struct PlotData {
  std::string variable;
  AtomicFile& file;
};

// Stages SCRIPT (COMMENT, the variables naming DATA and `image` naming IMAGE, then BODY,
// which uses them: `set output image`, `plot data using ...`) and draws IMAGE from the
// staged DATA (closed first). When gnuplot is missing or fails, IMAGE is left out of the
// set and an earlier IMAGE is retired (output_file.hpp), and PlotResult says why. Throws
// Interrupted (gnuplot stopped) and OutputError (also for a PNG cut short: a full disk).
PlotResult draw_picture(OutputSet& set, const std::filesystem::path& script, const std::string& comment,
                        const std::vector<PlotData>& data, const std::filesystem::path& image,
                        const std::string& body);

// The picture's files of OUT_DIR retired, for a run that draws none (--no-plot).
void retire_picture(OutputSet& set, const std::filesystem::path& script, const std::filesystem::path& image);

// gnuplot exits 0 even when the disk filled up under its PNG: a picture is complete only
// when FILE is a regular file with the PNG signature and the IEND chunk at its end.
// Throws OutputError naming SHOWN_AS (the file the user will look for) otherwise.
void check_complete_png(const std::filesystem::path& file, const std::filesystem::path& shown_as);

// TEXT as a gnuplot string literal: single quotes, a quote doubled ('it''s').
std::string gnuplot_quoted(const std::string& text);

// Runs gnuplot on SCRIPT, with each (variable, value) of STRINGS set first (gnuplot -e).
// False with a one-line reason when gnuplot is missing, fails, or does not finish within
// 5 minutes. Throws Interrupted on SIGINT/SIGTERM, after stopping and reaping gnuplot.
bool run_gnuplot(const std::filesystem::path& script, std::string& message,
                 const std::vector<std::pair<std::string, std::string>>& strings = {});

}  // namespace softpinch::io
