// Shared main: records the commit and the CPU model in the JSON context.
#include <fstream>
#include <string>

#include <benchmark/benchmark.h>

namespace {
std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown";
}
}  // namespace

int main(int argc, char** argv) {
  // benchmarks/run.sh passes the commit measured as --benchmark_context; without it, the
  // commit the build was configured at.
  bool has_commit = false;
  for (int i = 1; i < argc; ++i) has_commit |= std::string(argv[i]).find("softpinch_commit=") != std::string::npos;
  if (!has_commit) benchmark::AddCustomContext("softpinch_commit", SOFTPINCH_COMMIT);
  benchmark::AddCustomContext("cpu_model", cpu_model());
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
