// imrl-bench: the benchmarks of docs/performance.md. Prints one line per figure (the median over
// the timed repetitions, with their extremes) as soon as it is measured.
#include "benchmarks.hpp"

#include <boost/dll/runtime_symbol_info.hpp>
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <thread>
#include <unistd.h>

namespace {

namespace fs = std::filesystem;
using namespace imrl::bench;

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("model name", 0) == 0) {
      const std::size_t colon = line.find(':');
      if (colon != std::string::npos) return line.substr(line.find_first_not_of(' ', colon + 1));
    }
  }
  return "unknown CPU";
}

/// The 1-, 5- and 15-minute load averages: other work on the machine moves every figure.
std::string load_average() {
  std::ifstream in("/proc/loadavg");
  double one = 0, five = 0, fifteen = 0;
  if (!(in >> one >> five >> fifteen)) return "unknown";
  return fmt::format("{:.2f} {:.2f} {:.2f}", one, five, fifteen);
}

/// Three significant figures, without an exponent for the magnitudes the benchmarks produce.
std::string number(double v) {
  const double a = std::abs(v);
  if (a >= 100) return fmt::format("{:.0f}", v);
  if (a >= 10) return fmt::format("{:.1f}", v);
  if (a >= 1 || a == 0) return fmt::format("{:.2f}", v);
  return fmt::format("{:.3g}", v);
}

} // namespace

int main(int argc, char** argv) {
  CLI::App app{"imrl-bench: the benchmarks of docs/performance.md, each the median of timed repetitions after "
               "warm-ups",
               "imrl-bench"};
  bool smoke = false;
  std::vector<std::string> only;
  protocol timing;
  std::string manifest = IMRL_BENCH_MANIFEST;
  std::string json_file;
  std::vector<std::string> names;
  for (const group& g : groups()) names.emplace_back(g.name);
  app.add_flag("--smoke", smoke, "Tiny sizes, no warm-up, one repetition: checks that every benchmark runs");
  app.add_option("--only", only, "Run only these groups (repeatable)")->check(CLI::IsMember(names));
  app.add_option("--repetitions", timing.repetitions, "Timed repetitions of each measurement")
      ->check(CLI::Range(5, 1000));
  app.add_option("--warmups", timing.warmups, "Untimed repetitions before them")->check(CLI::Range(0, 100));
  app.add_option("--manifest", manifest, "The paper's experiment")->check(CLI::ExistingFile);
  app.add_option("--json", json_file, "Also write every figure to this file, as JSON");
  std::string footer = "Groups:";
  for (const group& g : groups()) footer += fmt::format("\n  {:<12} {}", g.name, g.summary);
  app.footer(footer);
  CLI11_PARSE(app, argc, argv);
  if (smoke) timing = protocol{0, 1};

  const fs::path bin = boost::dll::program_location().parent_path();
  context ctx;
  ctx.smoke = smoke;
  ctx.timing = timing;
  ctx.host = bin / "imrl";
  ctx.plugin_dir = bin.parent_path() / IMRL_PLUGIN_RELDIR;
  ctx.manifest = fs::absolute(manifest);
  ctx.scratch = fs::temp_directory_path() / fmt::format("imrl-bench-{}", ::getpid());
  fs::create_directories(ctx.scratch);
  if (const fs::path shm = "/dev/shm"; fs::is_directory(shm) && ::access(shm.c_str(), W_OK) == 0) {
    ctx.memory_scratch = shm / ctx.scratch.filename();
    fs::create_directories(ctx.memory_scratch);
  }

  const std::string machine = fmt::format("{} cores, {}, gcc {}, {} build", std::thread::hardware_concurrency(),
                                          cpu_model(), __VERSION__, IMRL_BENCH_BUILD_TYPE);
  fmt::print("imrl-bench: {}; load average {}\n", machine, load_average());
  fmt::print("{} warm-up(s), then the median [min .. max] of {} timed repetition(s)\n\n", timing.warmups,
             timing.repetitions);
  fmt::print("{:<12} {:<72} {:>9} {:>21}  {:<10} {}\n", "group", "measurement", "median", "[min .. max]", "unit", "note");
  nlohmann::json figures = nlohmann::json::array();
  const reporter print = [&](const figure& f) {
    fmt::print("{:<12} {:<72} {:>9} {:>21}  {:<10} {}\n", f.group, f.name, number(f.value.median),
               fmt::format("[{} .. {}]", number(f.value.min), number(f.value.max)), f.unit, f.note);
    std::fflush(stdout);
    figures.push_back({{"group", f.group}, {"name", f.name}, {"median", f.value.median}, {"min", f.value.min},
                       {"max", f.value.max}, {"unit", f.unit}, {"note", f.note}});
  };

  int failures = 0;
  for (const group& g : groups()) {
    if (!only.empty() && std::find(only.begin(), only.end(), g.name) == only.end()) continue;
    try {
      g.run(ctx, print);
    } catch (const std::exception& e) {
      fmt::print(stderr, "imrl-bench: {} failed: {}\n", g.name, e.what());
      ++failures;
    }
  }
  fmt::print("\nload average at the end: {}\n", load_average());
  std::error_code ignored;
  fs::remove_all(ctx.scratch, ignored);
  if (!ctx.memory_scratch.empty()) fs::remove_all(ctx.memory_scratch, ignored);
  if (!json_file.empty()) {
    std::ofstream out(json_file);
    out << nlohmann::json{{"machine", machine}, {"load_average_at_end", load_average()},
                          {"warmups", timing.warmups}, {"repetitions", timing.repetitions}, {"figures", figures}}
                .dump(2)
        << "\n";
  }
  return failures == 0 ? 0 : 1;
}
