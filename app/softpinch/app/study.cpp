#include "softpinch/app/study.hpp"

#include <memory>
#include <utility>

#include "softpinch/io/output_folder.hpp"
#include "softpinch/io/progress.hpp"
#include "softpinch/io/run_limits.hpp"
#include "softpinch/studies/study_mpi.hpp"
#include "softpinch/studies/study_folder.hpp"
#include "softpinch/studies/study_map_data.hpp"

namespace softpinch::app {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void refuse(const std::string& what, const std::string& why) {
  throw studies::StudyError(what + ": " + why + " (softpinch study --help)");
}

// What the real run would do, its refusals included (they throw as the run's would).
std::string dry_run_plan(const studies::StudyDesign& d, const StudyRequest& req, const StudyChoice& c,
                         const fs::path& dir) {
  if (c.sample >= 0) {
    if (c.sample >= d.sample_count())
      throw studies::StudyError("--sample " + req.sample + ": allowed is 0 to " + std::to_string(d.sample_count() - 1));
    studies::check_study_folder(d, dir, false);
    const fs::path replay = dir / ("sample_" + std::to_string(c.sample));
    if (const auto why = io::output_folder_refusal(replay)) throw io::OutputError(*why);
    return "would replay sample " + req.sample + " into " + replay.string();
  }
  if (req.plot_only) {
    studies::check_study_folder(d, dir, true);
    if (const auto why = io::output_folder_refusal(dir)) throw io::OutputError(*why);
    return "would redraw the maps from " + (dir / "samples.csv").string();
  }
  studies::check_study_cost(d, c.limits);
  const studies::StudyFolderState st =
      studies::check_study_directory(d, {.dir = dir, .fresh = req.fresh, .shard = c.shard});
  const std::string n = std::to_string(st.total) + " sample" + (st.total == 1 ? "" : "s");
  const std::string part = c.shard.whole() ? "" : " (shard " + c.shard.text() + ")";
  if (req.fresh && fs::exists(dir / "design.json"))
    return "would discard the earlier results in " + dir.string() + " and evaluate " + n + part;
  if (!st.started) return "would evaluate " + n + part + " into " + (dir / "samples.csv").string();
  if (st.finished == st.total)
    return "would find all " + n + part + " finished in " + (dir / "samples.csv").string() +
           " and write the results again";
  return "would continue " + (dir / "samples.csv").string() + ": " + std::to_string(st.finished) + " of " + n + part +
         " finished, " + std::to_string(st.total - st.finished) + " to evaluate";
}

// A study whose every sample failed has no metric to map (its pictures would fail in
// gnuplot): refused in one line naming the failures, its rows kept.
void refuse_if_every_sample_failed(const studies::StudyDesign& d, const fs::path& dir) {
  if (const auto why = studies::every_sample_failed(d, dir / "samples.csv")) throw studies::StudyError(*why);
}

std::string status_counts(const std::map<std::string, std::int64_t>& counts) {
  std::string s;
  for (const auto& [k, v] : counts) s += (s.empty() ? "" : ", ") + k + " " + std::to_string(v);
  return s;
}

studies::StudyRunSummary run(const studies::StudyDesign& d, const StudyRequest& req, const StudyChoice& c,
                             const fs::path& dir, const StudyRunner& runner) {
  studies::StudyRunOptions opt{.dir = dir,
                               .threads = c.threads,
                               .master_threads = c.master_threads,
                               .fresh = req.fresh,
                               .shard = c.shard,
                               .sets = req.sets,
                               .limits = c.limits};
  std::unique_ptr<io::Progress> progress;
  if (req.progress) {
    opt.progress = req.progress;
  } else if (!req.quiet) {
    progress = std::make_unique<io::Progress>("study " + d.name, 0, "samples", io::Progress::style_for(false));
    opt.progress_seconds = 0.1;  // io::Progress spaces the lines
    opt.progress = [&progress, last_shown = false](const studies::StudyProgress& p) mutable {
      progress->set_total(static_cast<double>(p.total));
      // The last line always, once: the run reports its end more than once.
      const bool last = p.done == p.total && !last_shown;
      last_shown = last_shown || last;
      if (p.done == p.total && !last) return;
      progress->update(static_cast<double>(p.done), status_counts(p.counts), last);
    };
  }
  studies::StudyRunSummary sum = runner ? runner(d, opt) : studies::run_study(d, opt);
  if (progress) progress->finish();
  return sum;
}

}  // namespace

StudyChoice check_study_options(const StudyRequest& a) {
  StudyChoice c;
  if (!a.threads.empty()) c.threads = static_cast<int>(io::parse_whole_option("--threads", a.threads, 1, 4096));
  if (!a.master_threads.empty())
    c.master_threads = static_cast<int>(io::parse_whole_option("--master-threads", a.master_threads, 0, 4096));
  if (!a.sample.empty()) c.sample = io::parse_whole_option("--sample", a.sample, 0, 999999999);
  if (a.shard_given) c.shard = studies::parse_shard(a.shard);
  if (!a.max_samples.empty()) c.limits.max_samples = io::parse_limit("--max-samples", a.max_samples);
  if (!a.max_steps.empty()) c.limits.max_steps = io::parse_limit("--max-steps", a.max_steps);
  const bool sample = c.sample >= 0;
  if (a.view && !sample) refuse("--view", "it views a replayed sample; it needs --sample I");
  if (sample) {
    for (const auto& [given, flag] : {std::pair{a.fresh, "--fresh"}, {a.plot_only, "--plot-only"},
                                      {a.shard_given, "--shard"}, {!a.threads.empty(), "--threads"},
                                      {!a.master_threads.empty(), "--master-threads"}})
      if (given)
        refuse(std::string("--sample ") + a.sample + " with " + flag,
               "a replay is one simulate run; remove " + std::string(flag));
  }
  if (a.plot_only) {
    for (const auto& [given, flag] : {std::pair{a.fresh, "--fresh"}, {!a.plot, "--no-plot"},
                                      {!a.threads.empty(), "--threads"}, {!a.master_threads.empty(), "--master-threads"}})
      if (given) refuse(std::string("--plot-only with ") + flag, "redrawing runs no sample; remove " + std::string(flag));
    if (!c.shard.whole())
      refuse("--plot-only --shard " + a.shard, "a shard has no maps; merge the shards (softpinch study merge) and draw those");
  }
  return c;
}

StudyReport study(const StudyRequest& req, const StudyRunner& runner) {
  if (req.study.empty())
    throw studies::StudyError("a study is required: softpinch study FILE [options], or softpinch study merge DIR_1 ... "
                              "DIR_N --out DIR (softpinch study --help)");
  StudyReport r;
  r.choice = check_study_options(req);
  const StudyChoice& c = r.choice;
  // Under mpirun, only rank 0 prints a dry run, replays or redraws.
  if (studies::mpi_launch_from_environment().rank > 0 && (req.dry_run || c.sample >= 0 || req.plot_only)) return r;
  r.design = studies::load_study(req.study, req.sets);
  const studies::StudyDesign& d = r.design;
  r.dir = req.out.empty() ? fs::path("out") / d.name : fs::path(req.out);
  if (req.warning)
    for (const auto& w : d.warnings) req.warning(w);
  if (req.dry_run) {
    r.action = StudyAction::dry_run;
    r.plan = dry_run_plan(d, req, c, r.dir);
  } else if (c.sample >= 0) {
    r.action = StudyAction::replay;
    r.replay = replay_sample(d, c.sample, r.dir, {req.plot, req.view, req.quiet});
  } else if (req.plot_only) {
    r.action = StudyAction::redraw;
    studies::check_study_folder(d, r.dir, true);
    refuse_if_every_sample_failed(d, r.dir);
    r.maps = write_study_maps(d, r.dir, true);
  } else {
    r.action = StudyAction::run;
    r.summary = run(d, req, c, r.dir, runner);
    const bool whole = !r.summary.worker && r.summary.outcome == studies::StudyOutcome::completed && c.shard.whole();
    if (whole) refuse_if_every_sample_failed(d, r.dir);
    if (whole && req.plot) r.maps = write_study_maps(d, r.dir, true);
  }
  return r;
}

}  // namespace softpinch::app
