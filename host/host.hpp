#pragma once
// What the host's commands share: where the host is installed, the registry, manifest loading,
// exit codes. Each command lives in commands/<name>.cpp and registers itself with add_<name>_command.

#include <imrl/registry/registry.hpp>
#include <imrl/runtime/manifest.hpp>
#include <imrl/runtime/results.hpp>
#include <imrl/runtime/runner.hpp>

#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace imrl::host {

inline constexpr int exit_ok = 0;
inline constexpr int exit_failed = 1;     ///< some runs or checks failed; what could be written was
inline constexpr int exit_user_error = 2; ///< bad input: the message says what and where

/// The folder holding bin/, lib/imrl/plugins and share/imrl (build tree or installation).
[[nodiscard]] std::filesystem::path install_root();
[[nodiscard]] std::filesystem::path builtin_plugin_dir();
/// A file installed under share/imrl.
[[nodiscard]] std::filesystem::path data_file(const std::string& name);
/// Python for the figure scripts: $IMRL_PYTHON, else Debian's /usr/bin/python3.
[[nodiscard]] std::string python_interpreter();

/// The built-in folder, then IMRL_PLUGIN_PATH.
[[nodiscard]] registry::registry make_registry();

/// How the host was built, for provenance.json and --version.
[[nodiscard]] std::string host_compiler();
[[nodiscard]] std::string git_commit();

/// The options every manifest-reading command takes.
struct manifest_options {
  std::string file;
  std::vector<std::string> overrides;
  std::optional<std::string> out; ///< --out, when given: an empty one is refused, not ignored
  int seeds = 0;
};
void add_manifest_options(CLI::App& cmd, manifest_options& o);
/// Reads, patches (--set, --seeds, --out) and resolves a manifest. Throws runtime::user_error.
[[nodiscard]] runtime::manifest load_manifest(const manifest_options& o, registry::registry& reg);

/// A command's action: returns the exit status; user_error escaping it is reported by main.
using command_action = std::function<int()>;

// Each adds its subcommand to `app` and returns what to run when it is chosen.
command_action add_run_command(CLI::App& app, const std::string& command_line);
command_action add_validate_command(CLI::App& app);
command_action add_plugins_command(CLI::App& app);
command_action add_describe_command(CLI::App& app);
command_action add_plot_command(CLI::App& app);
command_action add_compare_command(CLI::App& app);
command_action add_summary_command(CLI::App& app);
command_action add_check_command(CLI::App& app);
command_action add_new_command(CLI::App& app);
command_action add_gather_command(CLI::App& app);
command_action add_status_command(CLI::App& app);
command_action add_submit_command(CLI::App& app);

/// `word` as one word for the shell, whatever it holds.
[[nodiscard]] std::string single_quoted(const std::string& word);

/// One of the host's Python scripts (imrl_plot.py, imrl_compare.py), started ahead of its work
/// with --start-on-stdin: it loads its libraries, about half a second of the interpreter's time,
/// while the runs run, and reads the run directory once begin() lets it. Destroyed without that,
/// it ends without doing anything.
class started_script {
public:
  /// Starts `command` (a shell command line) with --start-on-stdin appended.
  explicit started_script(const std::string& command);
  started_script(const started_script&) = delete;
  started_script& operator=(const started_script&) = delete;
  ~started_script();
  /// Lets the script begin, once its input files are written; it runs meanwhile.
  void begin();
  /// Lets the script begin (when begin() has not) and waits for it to end: its status as
  /// std::system gives it (-1 when it could not be started).
  int begin_and_wait();

private:
  std::FILE* input_ = nullptr;
  bool begun_ = false;
};

/// The shell commands that draw a run directory's figures and compare its variants.
[[nodiscard]] std::string figure_command(const std::filesystem::path& run_dir);
[[nodiscard]] std::string comparison_command(const std::filesystem::path& run_dir, const std::string& baseline);

/// What draws and compares a sweep's results: the scripts, started ahead when plotting (the
/// figures', and with variants the comparison's), none without.
struct result_scripts {
  std::unique_ptr<started_script> figures;
  std::unique_ptr<started_script> comparison;
  /// The scripts for `m`'s run directory, started now; none when `plot` is false.
  [[nodiscard]] static result_scripts start(const runtime::manifest& m, bool plot);
  [[nodiscard]] bool plot() const { return figures != nullptr; }
};

/// What a sweep's finished runs give, written into m.output: the run directory's files (CSV,
/// summary.json, manifest, provenance), then, when `scripts` plot, the figures and, with
/// variants, their comparison; then the failed runs are listed. `imrl run` ends with it and `imrl
/// gather` is it, so that both write the same files. Runs marked missing (gather --partial) are
/// neither ok nor failed. Returns the exit status.
int write_results(const runtime::manifest& m, const std::vector<runtime::run_result>& results,
                  const runtime::provenance_info& info, result_scripts& scripts);

/// Draws a run directory's figures with the plotting script, the one started ahead when given.
/// Returns an exit status.
int draw_figures(const std::filesystem::path& run_dir, started_script* ahead = nullptr);
/// Compares a run directory's variants over seeds with the comparison script (comparison.md,
/// comparison.json, figures/compare-*) against `baseline`; when it is empty, against the
/// manifest's "baseline", else base, else the first variant. Runs the one started ahead when
/// given. Returns an exit status.
int compare_variants(const std::filesystem::path& run_dir, const std::string& baseline,
                     started_script* ahead = nullptr);

} // namespace imrl::host
