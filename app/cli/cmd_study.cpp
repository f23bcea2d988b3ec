// softpinch study: a parameter study (grid, Monte Carlo, Latin hypercube, Sobol) run in
// parallel and resumably into DIR, with its statistics and maps (docs/studies.md). The
// command only parses, calls app/study.hpp and prints.
#include <cstdint>
#include <cstdio>
#include <filesystem>

#include <unistd.h>

#include "commands.hpp"
#include "study_printing.hpp"
#include "softpinch/app/study.hpp"
#include "softpinch/io/exit_codes.hpp"
#include "softpinch/io/number_format.hpp"
#include "softpinch/studies/study_mpi.hpp"

namespace softpinch::cli {

namespace {

int print_replay(const app::StudyReport& r, bool view, bool quiet) {
  const app::SampleReplay& replay = *r.replay;
  const studies::SampleResult& s = replay.sample;
  const long long sample = r.choice.sample;
  if (!replay.run) {
    std::fprintf(stderr, "softpinch: error: sample %lld has no run to replay: %s\n", sample, s.error.c_str());
    return s.failure == studies::SampleFailure::integration_failed ? io::kExitIntegrationFailed : io::kExitBadInput;
  }
  if (!quiet || !replay.run->failure.empty()) {
    std::printf("softpinch study %s  sample %lld\n", r.design.name.c_str(), sample);
    const auto names = r.design.input_names();
    for (size_t k = 0; k < names.size(); ++k) std::printf("  %-13s %.17g\n", names[k].c_str(), s.inputs.values[k]);
    std::printf("  row           %s", replay.row.c_str());
  }
  return finish_simulate_run(replay.scenario, *replay.run, view, quiet);
}

// A run that did not complete: what is kept, and the exit code.
int print_unfinished(const studies::StudyRunSummary& sum, const std::filesystem::path& dir) {
  const long long kept = static_cast<long long>(sum.resumed + sum.evaluated), total = static_cast<long long>(sum.total);
  const std::string samples = (dir / "samples.csv").string();
  if (sum.outcome == studies::StudyOutcome::failed) {
    std::fprintf(stderr,
                 "softpinch: error: %s; %lld of %lld samples are finished and kept in %s; run the same command again "
                 "to continue\n",
                 sum.message.c_str(), kept, total, samples.c_str());
    return io::kExitBadInput;
  }
  std::fprintf(stderr,
               "softpinch: interrupted: %lld of %lld samples are finished and kept in %s; run the same command again "
               "to continue\n",
               kept, total, samples.c_str());
  if (sum.abandoned) {  // MPI: a rank is gone (mpirun is ending the job); what is kept is synced
    std::fflush(nullptr);
    _exit(io::kExitInterrupted);
  }
  return io::kExitInterrupted;
}

void print_run(const app::StudyReport& r) {
  const studies::StudyDesign& d = r.design;
  const studies::StudyRunSummary& sum = r.summary;
  const studies::StudyShard& shard = r.choice.shard;
  const auto& st = sum.statistics;
  std::printf("softpinch study %s  (%s), design %s%s\n", d.name.c_str(), d.source.string().c_str(),
              studies::design_hash(d).c_str(), shard.whole() ? "" : (", shard " + shard.text()).c_str());
  const std::string ranks = sum.ranks > 1 ? std::to_string(sum.ranks) + " ranks x " : "";
  std::printf("  samples       %lld (%lld evaluated now, %lld found finished), %s%d threads, %.3g s, %.1f samples/s\n",
              static_cast<long long>(sum.total), static_cast<long long>(sum.evaluated),
              static_cast<long long>(sum.resumed), ranks.c_str(), sum.threads, sum.wall_seconds,
              sum.evaluated > 0 ? static_cast<double>(sum.evaluated) / sum.wall_seconds : 0.0);
  print_status_counts(st);
  if (!shard.whole()) {
    print_written(r.dir);
    std::printf("  next          softpinch study merge DIR_1 ... DIR_%lld --out DIR, once every shard is finished\n",
                static_cast<long long>(shard.count));
    return;
  }
  print_fraction("held", st["basin_stability"]["held"]);
  if (st["basin_stability"].contains("held_and_stable"))
    print_fraction("held & stable", st["basin_stability"]["held_and_stable"]);
  print_written(r.dir);
  print_sensitivity(d, r.dir, st);
  if (r.maps) print_maps(*r.maps);
}

// run_study, or under mpirun the MPI runner (refused where this build has none).
studies::StudyRunSummary run_here_or_across_ranks(const studies::StudyDesign& d, const studies::StudyRunOptions& opt) {
  const studies::MpiLaunch launch = studies::mpi_launch_from_environment();
#ifdef SOFTPINCH_WITH_MPI
  return launch.launched ? studies::run_study_mpi(d, opt) : studies::run_study(d, opt);
#else
  if (launch.ranks > 1)
    throw studies::StudyError("this softpinch is built without MPI, so each of the " + std::to_string(launch.ranks) +
                              " ranks would run the whole study into " + opt.dir.string() +
                              ": refused; rebuild with MPI (docs/studies.md) or run one process");
  return studies::run_study(d, opt);
#endif
}

int run_study_command(app::StudyRequest req) {
  req.warning = [](const std::string& w) { std::fprintf(stderr, "softpinch: warning: %s\n", w.c_str()); };
  const app::StudyReport r = app::study(req, run_here_or_across_ranks);
  switch (r.action) {
    case app::StudyAction::skipped: return io::kExitDone;
    case app::StudyAction::dry_run:
      std::printf("%s  %s\n", studies::describe_design(r.design).c_str(), r.plan.c_str());
      return io::kExitDone;
    case app::StudyAction::replay: return print_replay(r, req.view, req.quiet);
    case app::StudyAction::redraw:
      if (req.quiet) return io::kExitDone;
      std::printf("softpinch study %s  maps redrawn from %s\n", r.design.name.c_str(),
                  (r.dir / "samples.csv").string().c_str());
      print_maps(*r.maps);
      return io::kExitDone;
    case app::StudyAction::run: break;
  }
  const studies::StudyRunSummary& sum = r.summary;
  if (sum.worker)  // an MPI rank other than 0: rank 0 reports
    return sum.outcome == studies::StudyOutcome::completed     ? io::kExitDone
           : sum.outcome == studies::StudyOutcome::interrupted ? io::kExitInterrupted
                                                               : io::kExitBadInput;
  if (sum.outcome != studies::StudyOutcome::completed) return print_unfinished(sum, r.dir);
  if (!req.quiet) print_run(r);  // nothing printed on success with --quiet; the maps are drawn
  return io::kExitDone;
}

}  // namespace

Command add_study_command(CLI::App& app) {
  const auto [sub, args] = add_subcommand<app::StudyRequest>(app,
      "study", "a parameter study over a grid and/or random inputs, in parallel and resumable; writes "
               "DIR/samples.csv, DIR/study.json and maps (docs/studies.md)");
  sub->add_option("study", args->study, "a shipped study (spin_map, stiffness_damping_map, damping_decades, pose_basin, ...) or a .toml path");
  sub->add_option("--set", args->sets, "override one setting of the base scenario, NAME=VALUE (repeatable)")
      ->type_name("NAME=VALUE")
      ->allow_extra_args(false);
  sub->add_option("--out", args->out, "output folder (default out/STUDY)")->type_name("DIR");
  sub->add_option("--threads", args->threads, "threads, a whole number from 1 to 4096 (default: every core)")
      ->type_name("N");
  sub->add_flag("--fresh", args->fresh, "discard DIR's earlier results (every file of the earlier run) and start over");
  sub->add_flag("--dry-run", args->dry_run,
                "print the resolved design and what the run would do (start, continue, or the refusal), writing nothing");
  sub->add_option("--sample", args->sample, "replay sample I as a simulate run into DIR/sample_I (trajectory, summary, picture) and print its row")
      ->type_name("I");
  sub->add_flag("--view", args->view, "with --sample: also write the replay's view.html (the run in 3-D)");
  sub->add_flag("--plot-only", args->plot_only, "redraw the maps from DIR's finished results");
  sub->add_flag_function("--no-plot", [args](std::int64_t) { args->plot = false; }, "do not draw the maps");
  sub->add_flag("--quiet", args->quiet, "no progress lines, and nothing printed on success");
  sub->add_option("--shard", args->shard, "run shard I of N only: the samples i with i mod N = I-1 (job arrays)")
      ->type_name("I/N")
      ->each([args](const std::string&) { args->shard_given = true; });
  const studies::StudyLimits limits;
  sub->add_option("--max-samples", args->max_samples,
                  "refuse designs of more samples than N (default " + io::format_number(limits.max_samples) + ")")
      ->type_name("N");
  sub->add_option("--max-steps", args->max_steps,
                  "refuse designs whose sample runs need more integration steps than N each (default " +
                      io::format_number(limits.max_steps) + ")")
      ->type_name("N");
  sub->add_option("--master-threads", args->master_threads,
                  "under mpirun: rank 0's evaluating threads, 0 to 4096 (default --threads; 0: rank 0 only hands out work)")
      ->type_name("N");
  const Command merge = add_study_merge_command(sub);
  return {sub, [args, merge] { return merge.app->parsed() ? merge.run() : run_study_command(*args); }};
}

}  // namespace softpinch::cli
