// main() of the Google Benchmark programs: CLI11 for the program's own options (--help, --json,
// sizes), as in the examples; the --benchmark_* flags are passed through to Google Benchmark.
#pragma once

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cli.hpp>
#include <functional>
#include <iostream>
#include <string>
#include <vector>

namespace strata::benchmarks {

/// The console table as usual, and every run kept for the one-line JSON summary.
class RecordingReporter : public benchmark::ConsoleReporter {
 public:
  /// Colours only on a terminal, as Google Benchmark's own default reporter.
  RecordingReporter() : ConsoleReporter(isatty(STDOUT_FILENO) ? OO_ColorTabular : OO_Tabular) {}
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      if (r.error_occurred) continue;
      nlohmann::ordered_json j;
      j["real_time"] = r.GetAdjustedRealTime();
      j["cpu_time"] = r.GetAdjustedCPUTime();
      j["time_unit"] = benchmark::GetTimeUnitString(r.time_unit);
      j["iterations"] = r.iterations;
      for (const auto& [name, counter] : r.counters) j[name] = counter.value;
      runs_[r.benchmark_name()] = j;
    }
  }
  const nlohmann::ordered_json& runs() const { return runs_; }

 private:
  nlohmann::ordered_json runs_ = nlohmann::ordered_json::object();
};

/// Parses `app` (with examples::runProgram's exit codes), runs the registered benchmarks, then
/// `report` (summary lines, ratios), which may add to the JSON object; with --json that object
/// (the benchmarks' times and counters under "benchmarks", and what `report` added) is the last
/// line. An unknown argument that does not start with --benchmark_ is a usage error (exit code 2).
inline int runBenchmarks(CLI::App& app, int argc, char** argv,
                         const std::function<void(nlohmann::ordered_json&)>& report = {}) {
  bool json = false;
  app.add_flag("--json", json, "print one JSON object (times, counters, ratios) as the last line");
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
    RecordingReporter reporter;
    benchmark::RunSpecifiedBenchmarks(&reporter);
    benchmark::Shutdown();
    nlohmann::ordered_json out;
    out["benchmarks"] = reporter.runs();
    if (report) report(out);
    if (json) std::cout << out.dump() << "\n";
    return 0;
  });
}

}  // namespace strata::benchmarks
