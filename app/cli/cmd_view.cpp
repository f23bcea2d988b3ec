// softpinch view DIR: the 3-D view of a run, DIR/view.html (app/view.hpp).
#include <cstdio>
#include <filesystem>
#include <memory>

#include "commands.hpp"
#include "softpinch/io/exit_codes.hpp"
#include "softpinch/app/view.hpp"

namespace softpinch::cli {

namespace {

struct ViewArgs {
  std::string dir, out;
};

int run_view(const ViewArgs& a) {
  if (!app::viewer_available()) throw app::ViewError(app::viewer_missing_reason());
  const app::ViewResult r = app::write_view(std::filesystem::path(a.dir), std::filesystem::path(a.out));
  std::printf("softpinch view  %s\n", a.dir.c_str());
  std::printf("  frames        %zu of %zu samples", r.frames, r.samples);
  if (r.stride > 1) std::printf(" (every %zu-th, and the last)", r.stride);
  std::printf("\n");
  if (!r.failure.empty()) std::printf("  ends on       %s\n", r.failure.c_str());
  std::printf("  wrote         %s (%.2f MB; open it in a browser, it needs no network)\n", r.file.string().c_str(),
              double(r.bytes) / 1e6);
  return io::kExitDone;
}

}  // namespace

Command add_view_command(CLI::App& app) {
  const auto [sub, args] = add_subcommand<ViewArgs>(app,
      "view", "write DIR/view.html: an interactive 3-D view of the run in DIR, one file that opens in any browser");
  sub->add_option("DIR", args->dir, "output folder of `softpinch simulate` (trajectory.csv, summary.json)")
      ->required()
      ->type_name("DIR");
  sub->add_option("--out", args->out, "write the page here instead of DIR/view.html")->type_name("FILE");
  return {sub, [args] { return run_view(*args); }};
}

}  // namespace softpinch::cli
