#include "host.hpp"

#include "imrl_build_info.hpp"

#include <imrl/plugin.hpp>
#include <imrl/runtime/digest.hpp>

#include <boost/dll/runtime_symbol_info.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <sys/wait.h>

namespace imrl::host {

namespace fs = std::filesystem;

fs::path install_root() { return boost::dll::program_location().parent_path().parent_path(); }
fs::path builtin_plugin_dir() { return install_root() / IMRL_PLUGIN_RELDIR; }
fs::path data_file(const std::string& name) { return install_root() / IMRL_DATA_RELDIR / name; }

std::string python_interpreter() {
  const char* python = std::getenv("IMRL_PYTHON");
  return python != nullptr && *python != '\0' ? python : "/usr/bin/python3";
}

registry::registry make_registry() {
  return registry::registry(registry::registry::default_search_path(builtin_plugin_dir()));
}

std::string host_compiler() {
  const build_fingerprint& f = this_build_fingerprint;
  return fmt::format("{} {} C++{} nlohmann-json {} ({})", f.compiler, f.stdlib, f.cxx_standard, f.json_abi,
                     IMRL_BUILD_TYPE);
}

std::string git_commit() { return IMRL_GIT_COMMIT; }

void add_manifest_options(CLI::App& cmd, manifest_options& o) {
  cmd.add_option("manifest", o.file, "The experiment manifest (JSON)")->required();
  cmd.add_option("--set", o.overrides, "Override a value: /json/pointer=value (repeatable)");
  cmd.add_option("--out", o.out, "Run directory (default: the manifest's output, else runs/<name>)");
  cmd.add_option("--seeds", o.seeds, "Run this many seeds (indices 0..N-1) instead of the manifest's")
      ->check(CLI::PositiveNumber);
}

runtime::manifest load_manifest(const manifest_options& o, registry::registry& reg) {
  const runtime::manifest_source source = runtime::read_manifest_file(o.file);
  nlohmann::json doc = runtime::parse_manifest(source);
  for (const std::string& assignment : o.overrides) runtime::apply_override(doc, assignment);
  if (o.seeds > 0) {
    const nlohmann::json root = doc.contains("seeds") && doc["seeds"].is_object() && doc["seeds"].contains("root")
                                    ? doc["seeds"]["root"]
                                    : nlohmann::json(0);
    doc["seeds"] = {{"count", o.seeds}, {"root", root}};
  }
  if (o.out) {
    if (o.out->empty())
      throw runtime::user_error("run.output_path",
                                "--out \"\": an empty path names no run directory; give the run directory's path");
    doc["output"] = fs::absolute(*o.out).string();
  }
  runtime::manifest m = runtime::resolve_manifest(doc, source, reg);
  // A path the run directory cannot be made at is input to refuse, not a failure midway.
  std::error_code ec;
  if (!fs::exists(m.output, ec) && ec == std::errc::too_many_symbolic_link_levels)
    throw runtime::user_error("run.output_path",
                              fmt::format("the run directory {} cannot be made: its path leads through a loop of "
                                          "symbolic links; give another --out, or remove the loop",
                                          m.output.string()));
  return m;
}

std::string single_quoted(const std::string& word) {
  std::string quoted = "'";
  for (const char c : word)
    quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

started_script::started_script(const std::string& command) {
  // The interpreter's absence is said once, when the script is needed, not also by the shell now.
  const fs::path python = python_interpreter();
  if (python.is_absolute() && !fs::exists(python)) return;
  std::fflush(stdout);
  // Ctrl-C while the runs run is the host's to handle (it saves what ran and says how to resume):
  // the waiting script ignores it, and is ended by the end of its input.
  input_ = ::popen(("trap '' INT; exec " + command + " --start-on-stdin").c_str(), "w");
}

started_script::~started_script() {
  if (input_ != nullptr) ::pclose(input_); // end of input: the script ends without a word
}

void started_script::begin() {
  if (input_ == nullptr || begun_) return;
  begun_ = true;
  // A script that has died already must not take the host with it (SIGPIPE): its status says it.
  const auto previous = std::signal(SIGPIPE, SIG_IGN);
  std::fputs("begin\n", input_);
  std::fflush(input_);
  std::signal(SIGPIPE, previous);
}

int started_script::begin_and_wait() {
  if (input_ == nullptr) return -1;
  begin();
  const int status = ::pclose(input_);
  input_ = nullptr;
  return status;
}

std::string figure_command(const fs::path& run_dir) {
  return fmt::format("{} {} {}", single_quoted(python_interpreter()), single_quoted(data_file("imrl_plot.py").string()),
                     single_quoted(run_dir.string()));
}

std::string comparison_command(const fs::path& run_dir, const std::string& baseline) {
  std::string command = fmt::format("{} {} {}", single_quoted(python_interpreter()),
                                    single_quoted(data_file("imrl_compare.py").string()),
                                    single_quoted(run_dir.string()));
  if (!baseline.empty()) command += " --baseline " + single_quoted(baseline);
  return command;
}

result_scripts result_scripts::start(const runtime::manifest& m, bool plot) {
  result_scripts scripts;
  if (!plot) return scripts;
  scripts.figures = std::make_unique<started_script>(figure_command(m.output));
  if (m.variants.size() > 1) scripts.comparison = std::make_unique<started_script>(comparison_command(m.output, ""));
  return scripts;
}

int draw_figures(const fs::path& run_dir, started_script* ahead) {
  const fs::path script = data_file("imrl_plot.py");
  if (!fs::exists(script)) {
    fmt::print(stderr, "imrl plot: the plotting script is missing ({}): reinstall imrl\n", script.string());
    return exit_user_error;
  }
  const std::string command = figure_command(run_dir);
  const int status = ahead != nullptr ? ahead->begin_and_wait() : std::system(command.c_str());
  if (status == 0) return exit_ok;
  // As the comparison script does, the figure script exits with the host's status for bad input
  // after saying in one line which figure it could not write and why; anything else is the
  // interpreter's or its libraries' failure.
  if (WIFEXITED(status) && WEXITSTATUS(status) == exit_user_error) return exit_user_error;
  fmt::print(stderr, "imrl plot: drawing the figures failed ({}); is python3-matplotlib installed?\n", command);
  return exit_failed;
}

int write_results(const runtime::manifest& m, const std::vector<runtime::run_result>& results,
                  const runtime::provenance_info& info, result_scripts& scripts) {
  // The figures are drawn while the files they do not read are written.
  runtime::write_run_directory(m.output, m, results, info, [&scripts] {
    if (scripts.figures) scripts.figures->begin();
  });
  int plotted = scripts.plot() ? draw_figures(m.output, scripts.figures.get()) : exit_ok;
  // With variants, their comparison over seeds follows the figures; without plotting, neither.
  if (plotted == exit_ok && scripts.comparison) plotted = compare_variants(m.output, "", scripts.comparison.get());
  // The result itself, from the files just written: what `imrl summary` prints again.
  fmt::print("{}", runtime::format_digest(runtime::read_results_digest(m.output)));
  // Before any line on stderr, so that a terminal or a log shows them in this order.
  std::fflush(stdout);
  const auto failed = static_cast<std::size_t>(
      std::count_if(results.begin(), results.end(), [](const runtime::run_result& r) { return !r.ok && !r.missing; }));
  const auto ok = static_cast<std::size_t>(
      std::count_if(results.begin(), results.end(), [](const runtime::run_result& r) { return r.ok; }));
  if (failed > 0) {
    for (const auto& r : results) {
      if (!r.ok && !r.missing)
        fmt::print(stderr, "  {} seed {}: {}\n", m.variants[r.variant_index].variant, r.seed, r.error);
    }
    fmt::print(stderr, "imrl: {} of {} runs failed, {} ok; every finished run is written to {} (reasons in runs.csv)\n",
               failed, results.size(), ok, m.output.string());
    return exit_failed;
  }
  fmt::print("run directory: {}\n", m.output.string());
  return plotted;
}

} // namespace imrl::host
