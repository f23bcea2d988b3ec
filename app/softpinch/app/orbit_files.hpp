// What `softpinch orbit` writes (docs/outputs.md, "orbit"): orbit.json (the solve, its
// drift per period and multipliers with their errors), orbit.csv (one period from the
// point), orbit_multipliers.csv and orbit.png.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "softpinch/app/orbit.hpp"

namespace softpinch::app {

// orbit.csv's columns, in order, and one sample's values in that order.
const std::vector<std::string>& orbit_period_columns();
std::vector<double> orbit_period_values(const Model& m, const StateVector<double>& y, double t);

// Stages and commits the files into DIR; sets rep.plot. Throws OutputError and io::Interrupted.
void write_orbit_files(OrbitReport& rep, const std::filesystem::path& dir, bool plot);

}  // namespace softpinch::app
