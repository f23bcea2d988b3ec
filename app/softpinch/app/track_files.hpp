// What `softpinch track` writes (docs/outputs.md, "track"): family_track.csv (a row per
// window), track.json (the run, the fitted laws, the last member) and family_track.png.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "softpinch/app/track.hpp"

namespace softpinch::app {

// family_track.csv's columns, in order.
const std::vector<std::string>& track_columns();

// One row's values, in track_columns() order (member_found as 0/1).
std::vector<double> track_values(const analysis::TrackRow& row);

// track.json of a finished run.
nlohmann::json track_json(const TrackInputs& in, const TrackReport& rep);

// Stages and commits family_track.csv, track.json and (PLOT) family_track.png into DIR;
// sets rep.plot. Throws OutputError and io::Interrupted.
void write_track_files(TrackReport& rep, const std::filesystem::path& dir, bool plot);

}  // namespace softpinch::app
