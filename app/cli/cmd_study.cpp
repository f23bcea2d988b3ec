// softpinch study: a parameter study (grid, Monte Carlo, Latin hypercube, Sobol) run in
// parallel and resumably into DIR, with its statistics and maps (docs/studies.md). The
// command only parses, calls the studies library and prints.
#include <cstdio>
#include <filesystem>
#include <memory>

#include <unistd.h>

#include "commands.hpp"
#include "study_printing.hpp"
#include "softpinch/io/exit_codes.hpp"
#include "softpinch/io/interrupt.hpp"
#include "softpinch/io/output_file.hpp"
#include "softpinch/io/output_folder.hpp"
#include "softpinch/io/number_format.hpp"
#include "softpinch/io/run_limits.hpp"
#include "softpinch/app/view.hpp"
#include "softpinch/studies/study_checks.hpp"
#include "softpinch/app/study_maps.hpp"
#include "softpinch/app/study_replay.hpp"
#include "softpinch/studies/study_mpi.hpp"
#include "softpinch/studies/study_run.hpp"
#include "softpinch/studies/study_sample.hpp"

namespace softpinch::cli {

namespace {

struct StudyArgs {
  std::string file;
  std::vector<std::string> sets;
  std::string out;
  std::string threads, sample, master_threads;  // whole numbers, checked by parse_whole_option
  std::string max_samples, max_steps;           // the limits of study_checks.hpp, raised
  bool fresh = false, dry_run = false, quiet = false, plot_only = false, no_plot = false, view = false;
  std::string shard;  // --shard I/N
  bool shard_given = false;
};

// The options, checked together: a combination in which one would be accepted and ignored
// is refused, naming both.
struct StudyChoice {
  int threads = 0, master_threads = -1;
  long long sample = -1;
  studies::StudyShard shard;
  studies::StudyLimits limits;
};

StudyChoice check_study_options(const StudyArgs& a) {
  StudyChoice c;
  if (!a.threads.empty()) c.threads = static_cast<int>(io::parse_whole_option("--threads", a.threads, 1, 4096));
  if (!a.master_threads.empty())
    c.master_threads = static_cast<int>(io::parse_whole_option("--master-threads", a.master_threads, 0, 4096));
  if (!a.sample.empty()) c.sample = io::parse_whole_option("--sample", a.sample, 0, 999999999);
  if (a.shard_given) c.shard = studies::parse_shard(a.shard);
  if (!a.max_samples.empty()) c.limits.max_samples = io::parse_limit("--max-samples", a.max_samples);
  if (!a.max_steps.empty()) c.limits.max_steps = io::parse_limit("--max-steps", a.max_steps);
  const bool sample = c.sample >= 0;
  auto refuse = [](const std::string& what, const std::string& why) {
    throw studies::StudyError(what + ": " + why + " (softpinch study --help)");
  };
  if (a.view && !sample) refuse("--view", "it views a replayed sample; it needs --sample I");
  if (sample) {
    for (const auto& [given, flag] : {std::pair{a.fresh, "--fresh"}, {a.plot_only, "--plot-only"},
                                      {a.shard_given, "--shard"}, {!a.threads.empty(), "--threads"},
                                      {!a.master_threads.empty(), "--master-threads"}})
      if (given) refuse(std::string("--sample ") + a.sample + " with " + flag, "a replay is one simulate run; remove " + std::string(flag));
  }
  if (a.plot_only) {
    for (const auto& [given, flag] : {std::pair{a.fresh, "--fresh"}, {a.no_plot, "--no-plot"},
                                      {!a.threads.empty(), "--threads"}, {!a.master_threads.empty(), "--master-threads"}})
      if (given) refuse(std::string("--plot-only with ") + flag, "redrawing runs no sample; remove " + std::string(flag));
    if (!c.shard.whole())
      refuse("--plot-only --shard " + a.shard, "a shard has no maps; merge the shards (softpinch study merge) and draw those");
  }
  return c;
}

std::string status_counts(const std::map<std::string, std::int64_t>& counts) {
  std::string s;
  for (const auto& [k, v] : counts) s += (s.empty() ? "" : ", ") + k + " " + std::to_string(v);
  return s;
}

int run_replay(const studies::StudyDesign& d, const StudyArgs& a, long long sample, const std::filesystem::path& dir) {
  const app::SampleReplay replay = app::replay_sample(d, sample, dir, {!a.no_plot, a.view, a.quiet});
  const studies::SampleResult& r = replay.sample;
  if (!replay.run) {
    std::fprintf(stderr, "softpinch: error: sample %lld has no run to replay: %s\n", sample, r.error.c_str());
    return r.failure == studies::SampleFailure::integration_failed ? io::kExitIntegrationFailed : io::kExitBadInput;
  }
  if (!a.quiet || !replay.run->failure.empty()) {
    std::printf("softpinch study %s  sample %lld\n", d.name.c_str(), sample);
    const auto names = d.input_names();
    for (size_t k = 0; k < names.size(); ++k) std::printf("  %-13s %.17g\n", names[k].c_str(), r.inputs.values[k]);
    std::printf("  row           %s", replay.row.c_str());
  }
  return finish_simulate_run(replay.scenario, *replay.run, a.view, a.quiet);
}

// What the real run would do, its refusals included (they throw as the run's would).
int run_dry(const studies::StudyDesign& d, const StudyArgs& a, const StudyChoice& c, const std::filesystem::path& dir) {
  std::string plan;
  if (c.sample >= 0) {
    if (c.sample >= d.sample_count())
      throw studies::StudyError("--sample " + a.sample + ": allowed is 0 to " + std::to_string(d.sample_count() - 1));
    studies::check_study_folder(d, dir, false);
    const std::filesystem::path replay = dir / ("sample_" + std::to_string(c.sample));
    if (const auto why = io::output_folder_refusal(replay)) throw io::OutputError(*why);
    plan = "would replay sample " + a.sample + " into " + replay.string();
  } else if (a.plot_only) {
    studies::check_study_folder(d, dir, true);
    if (const auto why = io::output_folder_refusal(dir)) throw io::OutputError(*why);
    plan = "would redraw the maps from " + (dir / "samples.csv").string();
  } else {
    studies::check_study_cost(d, c.limits);
    studies::StudyRunOptions opt;
    opt.dir = dir;
    opt.fresh = a.fresh;
    opt.shard = c.shard;
    const studies::StudyFolderState st = studies::check_study_directory(d, opt);
    const std::string n = std::to_string(st.total) + " sample" + (st.total == 1 ? "" : "s");
    const std::string part = c.shard.whole() ? "" : " (shard " + c.shard.text() + ")";
    if (a.fresh && std::filesystem::exists(dir / "design.json"))
      plan = "would discard the earlier results in " + dir.string() + " and evaluate " + n + part;
    else if (!st.started)
      plan = "would evaluate " + n + part + " into " + (dir / "samples.csv").string();
    else if (st.finished == st.total)
      plan = "would find all " + n + part + " finished in " + (dir / "samples.csv").string() +
             " and write the results again";
    else
      plan = "would continue " + (dir / "samples.csv").string() + ": " + std::to_string(st.finished) + " of " + n +
             part + " finished, " + std::to_string(st.total - st.finished) + " to evaluate";
  }
  std::printf("%s  %s\n", studies::describe_design(d).c_str(), plan.c_str());
  return io::kExitDone;
}

int run_study_command(const StudyArgs& a) {
  if (a.file.empty())
    throw studies::StudyError("a study is required: softpinch study FILE [options], or softpinch study merge DIR_1 ... "
                              "DIR_N --out DIR (softpinch study --help)");
  const StudyChoice c = check_study_options(a);
  const studies::MpiLaunch launch = studies::mpi_launch_from_environment();
  // Under mpirun, only rank 0 prints a dry run, replays or redraws.
  if (launch.rank > 0 && (a.dry_run || c.sample >= 0 || a.plot_only)) return io::kExitDone;
  const studies::StudyDesign d = studies::load_study(a.file, a.sets);
  const std::filesystem::path dir = a.out.empty() ? std::filesystem::path("out") / d.name : std::filesystem::path(a.out);
  for (const auto& w : d.warnings) std::fprintf(stderr, "softpinch: warning: %s\n", w.c_str());
  if (a.dry_run) return run_dry(d, a, c, dir);
  if (c.sample >= 0) return run_replay(d, a, c.sample, dir);
  const studies::StudyShard& shard = c.shard;
  if (a.plot_only) {
    const app::StudyMaps maps = app::write_study_maps(d, dir, true);
    if (a.quiet) return io::kExitDone;
    std::printf("softpinch study %s  maps redrawn from %s\n", d.name.c_str(), (dir / "samples.csv").string().c_str());
    print_maps(maps);
    return io::kExitDone;
  }

  studies::StudyRunOptions opt;
  opt.dir = dir;
  opt.threads = c.threads;
  opt.fresh = a.fresh;
  opt.shard = shard;
  opt.sets = a.sets;
  opt.master_threads = c.master_threads;
  opt.limits = c.limits;
  const bool tty = isatty(fileno(stderr));
  if (!a.quiet) {
    opt.progress_seconds = tty ? 0.5 : 10.0;
    opt.progress = [tty](const studies::StudyProgress& p) {
      const double left = p.rate > 0 ? static_cast<double>(p.total - p.done) / p.rate : 0;
      std::fprintf(stderr, "%s  study  %lld / %lld samples, %.1f/s, ETA %.0f s  [%s]%s", tty ? "\r" : "",
                   static_cast<long long>(p.done), static_cast<long long>(p.total), p.rate, left,
                   status_counts(p.counts).c_str(), tty ? "\033[K" : "\n");
    };
  }
#ifdef SOFTPINCH_WITH_MPI
  const studies::StudyRunSummary sum = launch.launched ? studies::run_study_mpi(d, opt) : studies::run_study(d, opt);
#else
  if (launch.ranks > 1)
    throw studies::StudyError("this softpinch is built without MPI, so each of the " + std::to_string(launch.ranks) +
                              " ranks would run the whole study into " + dir.string() +
                              ": refused; rebuild with MPI (docs/studies.md) or run one process");
  const studies::StudyRunSummary sum = studies::run_study(d, opt);
#endif
  if (sum.worker)  // an MPI rank other than 0: rank 0 reports
    return sum.outcome == studies::StudyOutcome::completed     ? io::kExitDone
           : sum.outcome == studies::StudyOutcome::interrupted ? io::kExitInterrupted
                                                               : io::kExitBadInput;
  if (tty && !a.quiet) std::fprintf(stderr, "\n");
  if (sum.outcome == studies::StudyOutcome::failed) {
    std::fprintf(stderr,
                 "softpinch: error: %s; %lld of %lld samples are finished and kept in %s; run the same command again "
                 "to continue\n",
                 sum.message.c_str(), static_cast<long long>(sum.resumed + sum.evaluated),
                 static_cast<long long>(sum.total), (dir / "samples.csv").string().c_str());
    return io::kExitBadInput;
  }
  if (sum.outcome == studies::StudyOutcome::interrupted) {
    std::fprintf(stderr,
                 "softpinch: interrupted: %lld of %lld samples are finished and kept in %s; run the same command "
                 "again to continue\n",
                 static_cast<long long>(sum.resumed + sum.evaluated), static_cast<long long>(sum.total),
                 (dir / "samples.csv").string().c_str());
    if (sum.abandoned) {  // MPI: a rank is gone (mpirun is ending the job); what is kept is synced
      std::fflush(nullptr);
      _exit(io::kExitInterrupted);
    }
    return io::kExitInterrupted;
  }
  if (a.quiet) {  // nothing printed on success; the maps are still drawn
    if (shard.whole() && !a.no_plot) app::write_study_maps(d, dir, true);
    return io::kExitDone;
  }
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
    print_written(dir);
    std::printf("  next          softpinch study merge DIR_1 ... DIR_%lld --out DIR, once every shard is finished\n",
                static_cast<long long>(shard.count));
    return io::kExitDone;
  }
  print_fraction("held", st["basin_stability"]["held"]);
  if (st["basin_stability"].contains("held_and_stable"))
    print_fraction("held & stable", st["basin_stability"]["held_and_stable"]);
  print_written(dir);
  print_sensitivity(d, dir, st);
  if (!a.no_plot) print_maps(app::write_study_maps(d, dir, true));
  return io::kExitDone;
}

}  // namespace

Command add_study_command(CLI::App& app) {
  const auto [sub, args] = add_subcommand<StudyArgs>(app,
      "study", "a parameter study over a grid and/or random inputs, in parallel and resumable; writes "
               "DIR/samples.csv, DIR/study.json and maps (docs/studies.md)");
  sub->add_option("study", args->file, "a shipped study (spin_map, stiffness_damping_map, pose_basin) or a .toml path");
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
  sub->add_flag("--no-plot", args->no_plot, "do not draw the maps");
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
