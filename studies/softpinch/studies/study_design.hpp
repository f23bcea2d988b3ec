// A parameter study's design: a base scenario, what varies, and what each sample
// evaluates, read from a TOML study file and resolved into numbers (docs/studies.md).
//
// Samples. With G grid points (the full-factorial product of the axes; 1 without axes) and
// R random points per grid point (1 without random inputs), sample i is grid point
// g = i / R, replicate r = i mod R. The axes vary slowest-first in the order written. The
// random inputs of sample i are coordinates of point r of an R-point design keyed by
// (seed, g) (sampling.hpp), so they are a pure function of the study and i: any thread
// count, order or subset gives the same inputs, bit for bit.
#pragma once

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "softpinch/studies/sampling.hpp"
#include "softpinch/studies/sensitivity_design.hpp"
#include "softpinch/io/scenario.hpp"

namespace softpinch::studies {

// A bad study file or option; what() is one line naming the key, the value and what is allowed.
class StudyError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class AxisScale { list, lin, log };
std::string_view axis_scale_name(AxisScale s);

struct GridAxis {
  std::string name;                 // a real-valued setting; its column in samples.csv
  std::vector<std::string> tied;    // settings that take the same value (k2 with k1)
  AxisScale scale = AxisScale::list;
  std::vector<double> values;       // resolved, in the order sampled
};

enum class Distribution { uniform, log_uniform, normal };
std::string_view distribution_name(Distribution d);

struct RandomInput {
  std::string name;
  std::vector<std::string> tied;
  Distribution distribution = Distribution::uniform;
  double a = 0, b = 1;              // low and high (uniform, log-uniform), or mean and sd (normal)
  double value(double u) const;     // the input at design coordinate u ∈ (0, 1)
};

// How a sample's equilibrium X_d is reached when stability is evaluated.
enum class EquilibriumSource {
  simulation,  // the polished end of the sample's own run; a run whose motion has not died
               // down (the spin at c_φ = 0) is first continued with c_φ = settle_c_phi for
               // settle_time seconds, then polished (V does not contain c_φ, so X_d is an
               // equilibrium at the sample's own c_φ too); samples.csv says which
  ipopt,       // the minimising movement of §12 from the sample's pose (Ipopt, serialised)
  nlopt,       // the same with NLopt's SLSQP
};
std::string_view equilibrium_source_name(EquilibriumSource s);

struct EvaluationSpec {
  bool stability = false;           // also the equilibrium and its linearised stability
  EquilibriumSource equilibrium = EquilibriumSource::simulation;
  double settle_c_phi = 1e-3;       // [N m s] damping of the settling continuation
  double settle_time = 30;          // [s]
  // A run counts as settled when at its end the spin rate is within 1 % of its peak and every
  // joint rate is below this [rad/s].
  double settled_joint_rate = 1e-3;
  double spin_sample_spacing = 0.01;  // [s] spacing of the spin-rate samples behind the spin metrics
};

struct MapSpec {
  std::string metric = "spin_rms_final";  // the samples.csv column a grid map shows
  std::vector<std::string> scatter;       // two inputs for the scatter of a random design
};

// [sensitivity]: a global sensitivity analysis, a design of its own (no axes, no [random]);
// where its runs sit is sensitivity_design.hpp's, the estimators sensitivity_indices.hpp's.
struct SensitivitySpec {
  SensitivityMethod method = SensitivityMethod::none;
  std::int64_t samples = 0;           // Sobol': N base rows; Morris: r trajectories
  int levels = 4;                     // Morris: the grid's p levels
  std::uint64_t seed = 0;
  std::vector<std::string> outputs;   // numeric samples.csv columns, or "held"
  std::int64_t bootstrap = 1000;      // resamples for the intervals
  double confidence = 0.95;
  std::vector<RandomInput> inputs;    // the dummy among them varies no setting
  int dummy = -1;                     // its index, or -1
  bool active() const { return method != SensitivityMethod::none; }
  std::int64_t runs() const;          // N (d + 2) or r (d + 1)
};

struct StudyDesign {
  std::string name;                 // file stem, e.g. "spin_map"
  std::filesystem::path source;
  std::string description;          // the file's leading comment lines
  io::Scenario base;                    // the base scenario with the study's overrides
  std::vector<GridAxis> axes;
  DesignMethod method = DesignMethod::monte_carlo;
  std::int64_t replicates = 1;      // R: random points per grid point (1 without random inputs)
  std::uint64_t seed = 0;
  std::vector<RandomInput> random;
  EvaluationSpec evaluate;
  MapSpec maps;
  SensitivitySpec sensitivity;
  std::vector<std::string> warnings;  // e.g. Sobol with R not a power of 2

  std::int64_t grid_points() const;
  std::int64_t sample_count() const { return grid_points() * replicates; }
  // Column names of the varied inputs: the axes, then the random inputs (or the
  // sensitivity inputs).
  std::vector<std::string> input_names() const;
};

// The folder of the shipped studies: $SOFTPINCH_STUDY_DIR, else the source tree's studies/,
// else the installed share/softpinch/studies.
std::filesystem::path study_directory();

// NAME is a shipped study ("spin_map") or a path to a .toml file; SETS are --set NAME=VALUE
// overrides of the base scenario, applied after the file's own. Throws StudyError.
StudyDesign load_study(const std::string& name_or_path, const std::vector<std::string>& sets = {});

// One [[random.input]] (or [[sensitivity.input]]) as design.json records it.
nlohmann::json random_input_json(const RandomInput& in);

// The resolved design as JSON (every number, the base scenario's every setting); its hash
// identifies a study's results: FNV-1a 64 of its compact text and the toolkit's version
// (without a sensitivity design's outputs, bootstrap and confidence, which the rows do not
// depend on).
nlohmann::json design_json(const StudyDesign& d);
std::string design_hash(const StudyDesign& d);
// What identifies the rows in a design.json (design_json's, or a recorded one): without the
// study's name, how it ran (design_hash, version, study_file, sets, shard), and a
// sensitivity design's outputs, bootstrap and confidence (--plot-only recomputes the indices
// from the rows). design_hash hashes it; the record check compares it.
nlohmann::json design_identity(nlohmann::json j);
std::string toolkit_version();

// The inputs of sample i, in input_names() order.
struct SampleInputs {
  std::int64_t index = 0, grid_point = 0, replicate = 0;
  std::vector<double> values;
  // With [sensitivity]: where the sample sits in its design (sensitivity_design.hpp).
  std::string sobol_block;             // "A", "B", or the input's name for AB_i
  std::int64_t sobol_base = -1;        // the base row j
  std::int64_t morris_trajectory = -1;
  int morris_step = -1;
  std::string morris_input;            // the input the step moved; empty at step 0
};
void sample_inputs(const StudyDesign& d, std::int64_t i, SampleInputs& out);

// The grid point's axis values, in axis order.
std::vector<double> grid_values(const StudyDesign& d, std::int64_t grid_point);

// The base scenario with the sample's inputs applied (and their ties). Throws ScenarioError
// for a value out of a setting's range (a normal draw of k1 below 0). The cross-field rules
// (validate_scenario: Δx_d below the tip radius, ...) are left to the caller.
io::Scenario sample_scenario(const StudyDesign& d, const SampleInputs& in);

// The resolved design in words, for --dry-run.
std::string describe_design(const StudyDesign& d);

}  // namespace softpinch::studies
