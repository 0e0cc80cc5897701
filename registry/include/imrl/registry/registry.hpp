#pragma once
/// The plugin registry: finds plugin libraries on an ordered search path of folders, loads and
/// checks each once, resolves ids for the runtime, and lists what is installed and what is broken.

#include <imrl/runtime/resolver.hpp>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace imrl::registry {

enum class entry_status { ok, broken };

/// "ok" or "broken".
[[nodiscard]] std::string_view to_string(entry_status status) noexcept;

/// One library file found on the search path.
struct entry {
  std::filesystem::path path;
  entry_status status = entry_status::broken;
  /// The id the library declares; empty for a broken library whose descriptor could not be trusted.
  std::string id;
  /// Why the library is broken (the loader's message, or the duplicate id); empty when ok.
  std::string error;
  /// The checked plugin; set exactly when ok.
  std::shared_ptr<const runtime::loaded_plugin> plugin;
};

/// Not thread-safe: one registry is used by one thread at a time.
class registry final : public runtime::plugin_resolver {
public:
  /// Searches `search_path` in order; a folder given twice is searched once.
  explicit registry(std::vector<std::filesystem::path> search_path);

  /// `builtin_dir`, then the folders of IMRL_PLUGIN_PATH (colon-separated, empty entries ignored),
  /// each as given.
  [[nodiscard]] static std::vector<std::filesystem::path> default_search_path(const std::filesystem::path& builtin_dir);

  [[nodiscard]] const std::vector<std::filesystem::path>& search_path() const noexcept { return search_path_; }

  /// Every file with the shared-library suffix directly in each folder (sorted by name within a
  /// folder; a folder that does not exist is skipped), loaded and checked, one entry per file.
  /// None of a library's code runs in this process unless its dynamic symbols have the entry and
  /// a child process loaded it first without crashing, exiting, hanging or printing (the verdict
  /// cached per file; see src/probe.hpp).
  /// A library whose id an earlier ok library already provides is broken. Scans on the first call
  /// only; later calls return the same entries.
  [[nodiscard]] std::vector<entry> scan();

  /// Folders already in the search path are ignored; after a scan the new folders are scanned
  /// at once and their entries appended.
  void append_search_path(const std::vector<std::filesystem::path>& dirs) override;

  /// The ok library with this id. Throws user_error "registry.broken" when the id is declared
  /// only by broken libraries, "registry.unknown_id" (with "did you mean") when nothing declares it.
  [[nodiscard]] std::shared_ptr<const runtime::loaded_plugin> resolve(std::string_view id) override;

private:
  void scan_folder(const std::filesystem::path& dir);
  /// Adds `dir` unless the search path already has it; true when added.
  bool add_folder(const std::filesystem::path& dir);

  std::vector<std::filesystem::path> search_path_;
  std::vector<std::filesystem::path> folder_keys_; // the folders as compared for duplicates
  std::vector<entry> entries_;
  bool scanned_ = false;
};

/// The candidate nearest to `word` by edit distance when it is close enough to be a typo of it
/// (at most max(2, length / 4) edits away, and fewer edits than the word has characters); ties go
/// to the earliest candidate.
[[nodiscard]] std::optional<std::string> closest_match(std::string_view word, const std::vector<std::string>& candidates);

/// A JSON array, one object per entry: id, kind, version, summary, path, status, provides and
/// needs for an ok entry; id (null when unknown), path, status and error for a broken one.
[[nodiscard]] nlohmann::json to_json(const std::vector<entry>& entries);

/// An aligned table of the ok entries (ID, KIND, VERSION, SUMMARY, PATH), then the broken files,
/// each with its reason.
[[nodiscard]] std::string format_table(const std::vector<entry>& entries);

/// A header (id, kind, version, summary; provides; needs) and an aligned table of the parameters
/// (NAME, TYPE, DEFAULT, RANGE, UNIT, DESCRIPTION).
[[nodiscard]] std::string format_parameters(const plugin_descriptor& d);

} // namespace imrl::registry
