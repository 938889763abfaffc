// main() of the Google Benchmark programs: CLI11 for the program's own options (--help, --json,
// paths), as in the examples; the --benchmark_* flags are passed through to Google Benchmark.
#pragma once

#include <benchmark/benchmark.h>

#include <cli.hpp>
#include <functional>
#include <string>
#include <vector>

namespace strata::benchmarks {

/// Parses `app` (with examples::runProgram's exit codes), runs the registered benchmarks, then
/// `report` (summary lines, ratios, the --json object). An unknown argument that does not start
/// with --benchmark_ is a usage error (exit code 2).
inline int runBenchmarks(CLI::App& app, int argc, char** argv, const std::function<int()>& report) {
  app.allow_extras();
  app.footer("Google Benchmark's flags are passed through, with '=': e.g. --benchmark_filter=REGEX.");
  return examples::runProgram(app, argc, argv, [&] {
    std::vector<std::string> extras = app.remaining();
    std::vector<char*> args{argv[0]};
    for (std::string& a : extras) {
      if (a.rfind("--benchmark_", 0) != 0)
        throw examples::BadInput("unknown argument '" + a + "'", "command line");
      args.push_back(a.data());
    }
    int n = static_cast<int>(args.size());
    benchmark::Initialize(&n, args.data());
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return report();
  });
}

}  // namespace strata::benchmarks
