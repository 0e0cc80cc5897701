#pragma once
/// The conformance suite: the checks a plugin of each kind must pass, each run in a child process
/// of its own with a time limit, so that a plugin that crashes or hangs fails a check instead of
/// taking the checker down. `imrl check` and the GoogleTest adapter (gtest.hpp) both run these.

#include <imrl/plugin.hpp>

#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace imrl::conformance {

enum class verdict : std::uint8_t {
  pass,
  fail,
  skip, ///< the check does not apply to this plugin (the reason says why); not a failure
};

/// "pass", "fail" or "skip".
[[nodiscard]] std::string_view to_string(verdict v) noexcept;

/// One check of the catalogue.
struct check_info {
  std::string_view name;        ///< e.g. "environment.determinism"
  std::string_view description; ///< one line: what the contract asks
  /// The kind it applies to; nullopt for the checks every plugin takes.
  std::optional<plugin_kind> kind;
};

/// Every check, in the order they run: first those of every kind, then those of each kind.
[[nodiscard]] const std::vector<check_info>& catalogue();

/// The checks that apply to a plugin of `kind`, in catalogue order.
[[nodiscard]] std::vector<check_info> checks_for(plugin_kind kind);

/// The result of one check.
struct check_result {
  std::string name;
  verdict result = verdict::pass;
  std::string expected; ///< on failure: what the contract asks
  std::string actual;   ///< on failure: what happened instead
  std::string cause;    ///< on failure: the most likely cause; on skip: why the check does not apply
  std::string output;   ///< on failure: the end of what the plugin printed, if anything
  double seconds = 0.0;
};

struct options {
  /// Wall-clock limit of each check's child process; a check still running then is killed and fails.
  std::chrono::milliseconds time_limit{10000};
  /// Parameters the plugin is created with, over its defaults (the bound checks vary one at a time).
  nlohmann::json params = nlohmann::json::object();
  /// Folders searched for the environments on which a learner is run ("works with every
  /// environment it declares it supports"): the host's plugin search path. Empty: that check skips.
  std::vector<std::filesystem::path> environment_path;
  /// Names of the checks to run; empty: all that apply.
  std::vector<std::string> only;
  /// The kind the plugin is built as (imrl_add_plugin's KIND, `imrl check --kind`): a library that
  /// declares another fails plugin.load. nullopt: any kind.
  std::optional<plugin_kind> expected_kind;
};

/// Everything the suite found about one plugin library.
struct plugin_report {
  std::filesystem::path path;
  std::string id;                  ///< as its descriptor declares it; empty when it did not load
  std::optional<plugin_kind> kind; ///< nullopt when it did not load
  std::vector<check_result> checks;

  /// True when no check failed.
  [[nodiscard]] bool passed() const noexcept;
};

/// Runs every check that applies to the plugin library at `path` (plugin.load first, which finds
/// the kind), each in its own child process. The calling process must be single-threaded: it forks.
[[nodiscard]] plugin_report check_plugin(const std::filesystem::path& path, const options& opts = {});

/// What plugin.load found: its result and, when the library loaded, what it declares.
struct probe_result {
  check_result load;
  std::string id;
  std::optional<plugin_kind> kind; ///< nullopt when it did not load or declares no known kind
};

/// Runs plugin.load on the library at `path`, in a child process.
[[nodiscard]] probe_result probe(const std::filesystem::path& path, const options& opts = {});

/// Runs the one check `name` on the library at `path`, in a child process. Throws
/// std::invalid_argument for a name that is not in the catalogue.
[[nodiscard]] check_result run_check(const std::filesystem::path& path, std::string_view name,
                                     const options& opts = {});

/// The report as JSON: {"plugin", "id", "kind", "passed", "checks": [{"name", "description",
/// "result", "expected", "actual", "cause", "output", "seconds"}]}; empty fields are left out.
[[nodiscard]] nlohmann::json to_json(const plugin_report& report);

/// The report as text for a terminal: one line per check, and for a failure what was expected,
/// what happened and the probable cause, indented below it; then a count of each verdict.
[[nodiscard]] std::string format_report(const plugin_report& report);

} // namespace imrl::conformance
