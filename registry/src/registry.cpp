#include <imrl/registry/registry.hpp>

#include "probe.hpp"

#include <boost/dll/shared_library.hpp>
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cstdlib>
#include <numeric>

namespace imrl::registry {

namespace fs = std::filesystem;

std::string_view to_string(entry_status status) noexcept { return status == entry_status::ok ? "ok" : "broken"; }

namespace {

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> previous(b.size() + 1), current(b.size() + 1);
  std::iota(previous.begin(), previous.end(), std::size_t{0});
  for (std::size_t i = 1; i <= a.size(); ++i) {
    current[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t substitution = previous[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      current[j] = std::min({previous[j] + 1, current[j - 1] + 1, substitution});
    }
    std::swap(previous, current);
  }
  return previous[b.size()];
}

fs::path folder_key(const fs::path& dir) {
  std::error_code ec;
  fs::path key = fs::weakly_canonical(dir, ec);
  return ec ? dir.lexically_normal() : key;
}

/// `file` as an entry. It is loaded into this process only after what its file shows (its ELF
/// headers, the entry among its dynamic symbols) and a child process that loaded it first (see
/// probe.hpp) found nothing wrong: none of a library's code runs here before then.
entry load_entry(const fs::path& file, probe_cache& probes) {
  entry e;
  e.path = file;
  try {
    runtime::loaded_plugin::inspect(file);
    const probe_verdict verdict = probes.verdict_for(file, probe_time_limit());
    if (!verdict.loads) {
      e.id = verdict.plugin_id;
      e.error = verdict.error;
      return e;
    }
    e.plugin = runtime::loaded_plugin::load(file);
    e.id = std::string(e.plugin->id());
    e.status = entry_status::ok;
  } catch (const runtime::load_error& error) {
    e.id = error.plugin_id();
    e.error = error.what();
  }
  return e;
}

} // namespace

std::optional<std::string> closest_match(std::string_view word, const std::vector<std::string>& candidates) {
  const std::size_t limit = std::max<std::size_t>(2, word.size() / 4);
  const std::string* best = nullptr;
  std::size_t best_distance = 0;
  for (const std::string& candidate : candidates) {
    const std::size_t d = edit_distance(word, candidate);
    if (d <= limit && d < word.size() && (best == nullptr || d < best_distance)) {
      best = &candidate;
      best_distance = d;
    }
  }
  return best != nullptr ? std::optional<std::string>(*best) : std::nullopt;
}

registry::registry(std::vector<fs::path> search_path) {
  for (const fs::path& dir : search_path) add_folder(dir);
}

std::vector<fs::path> registry::default_search_path(const fs::path& builtin_dir) {
  std::vector<fs::path> dirs{builtin_dir};
  const char* variable = std::getenv("IMRL_PLUGIN_PATH");
  const std::string_view list = variable != nullptr ? variable : "";
  for (std::size_t start = 0; start <= list.size();) {
    const std::size_t colon = std::min(list.find(':', start), list.size());
    if (colon > start) dirs.emplace_back(list.substr(start, colon - start));
    start = colon + 1;
  }
  return dirs;
}

bool registry::add_folder(const fs::path& dir) {
  fs::path key = folder_key(dir);
  if (std::find(folder_keys_.begin(), folder_keys_.end(), key) != folder_keys_.end()) return false;
  folder_keys_.push_back(std::move(key));
  search_path_.push_back(dir);
  return true;
}

void registry::scan_folder(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return;
  const fs::path suffix = boost::dll::shared_library::suffix();
  std::vector<fs::path> files;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    std::error_code type_ec;
    if (it->path().extension() == suffix && it->is_regular_file(type_ec)) files.push_back(it->path());
  }
  std::sort(files.begin(), files.end(), [](const fs::path& a, const fs::path& b) { return a.filename() < b.filename(); });
  probe_cache probes(probe_cache::default_file());
  for (const fs::path& file : files) {
    entry e = load_entry(file, probes);
    if (e.status == entry_status::ok) {
      const auto first = std::find_if(entries_.begin(), entries_.end(), [&](const entry& earlier) {
        return earlier.status == entry_status::ok && earlier.id == e.id;
      });
      if (first != entries_.end()) {
        e.status = entry_status::broken;
        e.error = fmt::format("duplicate id {}: already provided by {}", e.id, first->path.string());
        e.plugin.reset();
      }
    }
    entries_.push_back(std::move(e));
  }
  probes.save();
}

std::vector<entry> registry::scan() {
  if (!scanned_) {
    for (const fs::path& dir : search_path_) scan_folder(dir);
    scanned_ = true;
  }
  return entries_;
}

void registry::append_search_path(const std::vector<fs::path>& dirs) {
  for (const fs::path& dir : dirs)
    if (add_folder(dir) && scanned_) scan_folder(dir);
}

std::shared_ptr<const runtime::loaded_plugin> registry::resolve(std::string_view id) {
  static_cast<void>(scan());
  const auto declares = [&](const entry& e) { return e.id == id; };
  for (const entry& e : entries_)
    if (e.status == entry_status::ok && declares(e)) return e.plugin;
  for (const entry& e : entries_)
    if (declares(e))
      throw runtime::user_error("registry.broken", fmt::format("plugin {} is broken: {}", id, e.error));

  std::vector<std::string> known;
  std::vector<std::string> folders;
  std::size_t unreadable = 0;
  for (const entry& e : entries_) {
    if (e.status == entry_status::ok) known.push_back(e.id);
    if (e.id.empty()) ++unreadable;
  }
  for (const fs::path& dir : search_path_) folders.push_back(dir.string());
  std::string message = fmt::format("no plugin with id '{}' in the search path ({})", id,
                                    folders.empty() ? std::string("empty") : fmt::format("{}", fmt::join(folders, ", ")));
  if (auto suggestion = closest_match(id, known)) message += fmt::format("; did you mean '{}'?", *suggestion);
  if (unreadable > 0)
    message += fmt::format(" ({} {} there could not be read: `imrl plugins` says why)", unreadable,
                           unreadable == 1 ? "library" : "libraries");
  throw runtime::user_error("registry.unknown_id", message);
}

} // namespace imrl::registry
