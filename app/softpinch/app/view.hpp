// The 3-D view of a run: DIR/view.html, one self-contained page (three.js inlined, no
// network at view time) that animates the fingers, the tips and the block of a run.
//
// The geometry is computed here, once, with the core library's own kinematics
// (compute_finger_kinematics, compute_contact_geometry) from the run's parameters and its
// state columns; the page only draws what it is given. The page template is built from
// viewer/ (HTML, JS, three.js from npm) when softpinch is configured with
// SOFTPINCH_BUILD_VIEWER, and compiled into this library, so a view is written from any
// directory. docs/outputs.md describes the file.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "softpinch/parameters.hpp"
#include "softpinch/simulator.hpp"
#include "softpinch/types.hpp"

namespace softpinch::app {

// A view that cannot be made: missing or malformed inputs, or no viewer in this build.
// what() is one line.
class ViewError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Whether this build holds the page template; when not, viewer_missing_reason() says
// what was missing when softpinch was configured (one line).
bool viewer_available();
std::string viewer_missing_reason();

// One sample of a run: the state columns of trajectory.csv that a view needs.
struct ViewSample {
  double t = 0;
  Vec3<double> q = Vec3<double>::Zero();     // q11, q20, q21 [rad]
  Vec3<double> x = Vec3<double>::Zero();     // object centre of mass, frame [m]
  Vec4<double> quat = Vec4<double>(1, 0, 0, 0);  // (w, x, y, z), body to frame
  double spin_rate = 0;                      // e_xᵀω_s [rad/s]
  double M_hat = 0;                          // [kg]
  double energy = 0;                         // E of MODEL.md §10 [J]
};

// Everything a view shows of one run.
struct ViewRun {
  std::string title;                       // e.g. "softpinch simulate paper"
  std::vector<std::string> overrides;      // the --set settings, shown under the title
  std::string status = "held";             // status_name of the run (or a study's "failed")
  std::string status_detail;               // an integration_failed run's failed check, if known
  double t_stop = std::numeric_limits<double>::quiet_NaN();  // when the run stopped (NaN: its last sample's t);
                                           // an integration_failed run stops after its last sample
  Parameters params;                       // the run's parameters (geometry, M)
  double dxd1 = 0, dxd2 = 0;               // desired compressions Δx_di [m]
  std::vector<ViewSample> samples;         // in time order; the last is the run's end
};

// The sample of state y at time t of a run of model m (for runs held in memory, such as
// a study's replayed sample). ws is scratch.
ViewSample view_sample(const Model& m, double t, const StateVector<double>& y, Workspace<double>& ws);

// DIR/trajectory.csv and DIR/summary.json of `softpinch simulate`. Throws ViewError naming
// the file and what is wrong.
ViewRun read_view_run(const std::filesystem::path& dir);

struct ViewOptions {
  // At most this many frames go into the page: longer runs keep every k-th sample (and
  // always the last), so the page stays a few MB and loads quickly.
  std::size_t max_frames = 4000;
};

struct ViewResult {
  std::filesystem::path file;
  std::size_t samples = 0, frames = 0, stride = 1;
  std::uintmax_t bytes = 0;
  std::string failure;  // the failed margin of a failed run, as the page names it; empty if held
};

// The page's data: compact JSON, every frame's points in frame coordinates (docs/outputs.md).
std::string view_data_json(const ViewRun& run, const ViewOptions& opt = {});

// The whole page. Throws ViewError when the build has no viewer.
std::string view_html(const ViewRun& run, const ViewOptions& opt = {});

// Writes FILE (checked, all-or-nothing). Throws ViewError, or OutputError for I/O.
ViewResult write_view(const ViewRun& run, const std::filesystem::path& file, const ViewOptions& opt = {});

// Reads DIR's run and writes DIR/view.html, or FILE when it is not empty.
ViewResult write_view(const std::filesystem::path& dir, const std::filesystem::path& file = {},
                      const ViewOptions& opt = {});

}  // namespace softpinch::app
