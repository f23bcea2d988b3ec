// softpinch study merge: the finished shards of a study joined into one result, checked
// (studies/study_merge.hpp), with its statistics and maps.
#include <cstdio>
#include <memory>

#include "commands.hpp"
#include "study_printing.hpp"
#include "softpinch/io/exit_codes.hpp"
#include "softpinch/io/interrupt.hpp"
#include "softpinch/studies/study_merge.hpp"

namespace softpinch::cli {

namespace {

// softpinch study merge DIR_1 ... DIR_N --out DIR
struct MergeArgs {
  std::vector<std::string> shards;
  std::string out, study;
  bool no_plot = false;
};

int run_merge_command(const MergeArgs& a) {
  studies::StudyMergeOptions opt;
  for (const auto& s : a.shards) opt.shards.emplace_back(s);
  opt.out = a.out;
  opt.study_file = a.study;
  const studies::StudyMergeSummary sum = studies::merge_study_shards(opt);
  const studies::StudyDesign& d = sum.design;
  const std::filesystem::path dir(a.out);
  std::printf("softpinch study merge %s  (%s), design %s\n", d.name.c_str(), d.source.string().c_str(),
              studies::design_hash(d).c_str());
  std::printf("  samples       %lld from %lld shards, each sample once, %.3g s\n", static_cast<long long>(sum.samples),
              static_cast<long long>(sum.shard_count), sum.wall_seconds);
  print_fraction("held", sum.statistics["basin_stability"]["held"]);
  print_written(dir);
  print_sensitivity(d, dir, sum.statistics);
  if (!a.no_plot) print_maps(app::write_study_maps(d, dir, true));
  return io::kExitDone;
}

}  // namespace

Command add_study_merge_command(CLI::App* study) {
  auto margs = std::make_shared<MergeArgs>();
  CLI::App* merge = study->add_subcommand(
      "merge", "join the finished shards of a study (--shard I/N runs) into one result, checked: one design, "
               "every sample once; writes DIR/samples.csv, study.json, basin.csv and maps");
  merge->add_option("shards", margs->shards, "the shards' folders (DIR_1 ... DIR_N, any order)")->required();
  merge->add_option("--out", margs->out, "the merged result's folder")->required()->type_name("DIR");
  merge->add_option("--study", margs->study,
                    "the study file the shards ran (default: the one their design.json names)")
      ->type_name("FILE");
  merge->add_flag("--no-plot", margs->no_plot, "do not draw the maps");
  return {merge, [margs] { return run_merge_command(*margs); }};
}

}  // namespace softpinch::cli
