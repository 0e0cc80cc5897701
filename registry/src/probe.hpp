#pragma once
/// Out-of-process probing of plugin libraries, as audio hosts scan their plugins: loading a
/// library runs its static constructors and its entry, and one that segfaults, aborts, calls
/// exit, hangs or writes to stdout would take the host, or its output, down with it. A child
/// process loads it first and reports the loader's verdict; the host loads only a library whose
/// child came back with "loads". Verdicts are cached per file, so only new or changed libraries
/// cost a child.

#include <chrono>
#include <filesystem>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

namespace imrl::registry {

struct probe_verdict {
  bool loads = false;
  /// The id the library declares, when the loader could read one.
  std::string plugin_id;
  /// Why it does not load, as the load_error's what() ("[imrl.loader.crashed] ..."); empty when it loads.
  std::string error;
  /// The time limit the child ran out of; zero unless it timed out.
  std::chrono::milliseconds timed_out_after{0};
  /// False when the probe itself could not run (no process or file to spare): the verdict says
  /// nothing lasting about the library, so it is not cached.
  bool lasting = true;
};

/// Loads `library` in a child process, with the child's stdout and stderr kept from the host's,
/// and reports what the loader said there, or how the child ended: "loader.crashed" (a signal),
/// "loader.exited" (it ended the child before the loader answered), "loader.timed_out" (killed
/// after `limit`), "loader.printed" (it wrote to stdout).
[[nodiscard]] probe_verdict probe_library(const std::filesystem::path& library, std::chrono::milliseconds limit);

/// The verdicts of earlier probes, in a JSON file, each under the library's path with its size,
/// modification time and SHA-256. A verdict is reused while the size and modification time are
/// the recorded ones, or, when only the time changed (a copy, a rebuild that produced the same
/// bytes), while the content hashes the same.
class probe_cache {
public:
  /// IMRL_PROBE_CACHE when set (empty: no cache), else $XDG_CACHE_HOME/imrl/probes.json, else
  /// $HOME/.cache/imrl/probes.json; nullopt when there is to be no cache.
  [[nodiscard]] static std::optional<std::filesystem::path> default_file();

  /// Reads `file`; a cache that is missing or unreadable is empty.
  explicit probe_cache(std::optional<std::filesystem::path> file);

  /// The cached verdict for `library`, else a fresh probe (remembered). A cached time-out is
  /// probed again when `limit` is longer than the one it ran out of.
  [[nodiscard]] probe_verdict verdict_for(const std::filesystem::path& library, std::chrono::milliseconds limit);

  /// Writes the cache back when a verdict was added, without the records of files that are gone;
  /// a cache that cannot be written is skipped (the next command probes again).
  void save();

private:
  std::optional<std::filesystem::path> file_;
  nlohmann::json records_ = nlohmann::json::object();
  bool changed_ = false;
};

/// IMRL_PROBE_TIMEOUT (seconds) when set and positive, else 10 s.
[[nodiscard]] std::chrono::milliseconds probe_time_limit();

} // namespace imrl::registry
