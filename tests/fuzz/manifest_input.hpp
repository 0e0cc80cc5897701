#pragma once
// What the manifest fuzz target checks on one input, shared by the fuzz target and by the
// regression test that replays every saved input in ordinary builds.
//
// An input is manifest text, optionally followed by a NUL byte and command-line overrides, one
// per line. It is parsed, patched and resolved against the in-tree plugins, linked in. Every
// outcome must be a resolved manifest or a user_error whose id is known and whose message names
// the file ("fuzz.json", or the override for manifest.override); anything else (another
// exception, a crash, a sanitizer report) is a bug. A message about a value goes on to name its JSON
// pointer and then says what is wrong.

#include <imrl/runtime/errors.hpp>
#include <imrl/runtime/manifest.hpp>
#include <imrl/runtime/resolver.hpp>

#include <continuous_playworld.hpp>
#include <count_novelty.hpp>
#include <distractor.hpp>
#include <episodic_novelty.hpp>
#include <event_novelty.hpp>
#include <forward_model.hpp>
#include <grid.hpp>
#include <gridworld.hpp>
#include <growing_map.hpp>
#include <hash_count.hpp>
#include <iac.hpp>
#include <learning_progress.hpp>
#include <linear_q_lambda.hpp>
#include <minigrid.hpp>
#include <none.hpp>
#include <options.hpp>
#include <playroom.hpp>
#include <playworld.hpp>
#include <q_lambda.hpp>
#include <q_learning.hpp>
#include <rnd.hpp>
#include <salient_novelty.hpp>
#include <surprise.hpp>
#include <tile_coding.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <exception>
#include <map>
#include <optional>
#include <string>
#include <string_view>

namespace imrl::fuzz {

/// The in-tree plugins, linked in, as the registry would resolve them (all but the Python signal,
/// which would embed an interpreter).
class in_tree_plugins final : public runtime::plugin_resolver {
public:
  in_tree_plugins() {
    for (const plugin_descriptor* d :
         {&gridworld::descriptor(), &playworld::descriptor(), &playroom::descriptor(), &distractor::descriptor(),
          &q_learning::descriptor(), &q_lambda::descriptor(), &options::descriptor(), &count_novelty::descriptor(),
          &salient_novelty::descriptor(), &surprise::descriptor(), &learning_progress::descriptor(),
          &none::descriptor(), &continuous_playworld::descriptor(), &linear_q_lambda::descriptor(),
          &grid::descriptor(), &tile_coding::descriptor(), &growing_map::descriptor(), &event_novelty::descriptor(),
          &rnd::descriptor(), &forward_model::descriptor(), &iac::descriptor(), &episodic_novelty::descriptor(),
          &hash_count::descriptor(), &minigrid::descriptor()})
      plugins_.emplace(d->id, runtime::loaded_plugin::from_descriptor(*d));
  }
  void append_search_path(const std::vector<std::filesystem::path>&) override {}
  std::shared_ptr<const runtime::loaded_plugin> resolve(std::string_view id) override {
    const auto found = plugins_.find(std::string(id));
    if (found == plugins_.end())
      throw runtime::user_error("registry.unknown_id", fmt::format("no plugin with id '{}' in the search path", id));
    return found->second;
  }

private:
  std::map<std::string, std::shared_ptr<const runtime::loaded_plugin>, std::less<>> plugins_;
};

inline constexpr std::string_view input_name = "fuzz.json";

/// The ids a manifest, its overrides and its plugins' resolution may fail with; "plugin.exception"
/// is a world that a task makes to read its events refusing its params.
inline bool known_id(std::string_view id) {
  constexpr std::array<std::string_view, 20> ids{
      "manifest.syntax",     "manifest.override",  "manifest.unknown_key",    "manifest.missing_key",
      "manifest.type",       "manifest.range",     "manifest.choice",         "manifest.kind",
      "manifest.capability", "manifest.reads",     "manifest.variant",        "manifest.conflict",
      "manifest.duplicate",  "manifest.sweep",     "manifest.nothing_to_run", "manifest.too_deep",
      "registry.unknown_id", "manifest.name",      "manifest.phase",          "plugin.exception"};
  return std::find(ids.begin(), ids.end(), id) != ids.end();
}

/// Whether `rest`, a message of error `id` after the file name, goes on ":<line>: /<pointer>: <what
/// is wrong>" (the line where the value is found). Syntax and nesting errors give a line and column
/// instead, an override its own text, and only the manifest as a whole has no pointer.
inline bool names_a_pointer(std::string_view id, std::string_view rest) {
  if (id == "manifest.syntax" || id == "manifest.too_deep" || id == "manifest.override") return true;
  if (rest.size() > 1 && rest[0] == ':' && rest[1] >= '0' && rest[1] <= '9')
    rest.remove_prefix(std::min(rest.find_first_not_of("0123456789", 1), rest.size()));
  if (!rest.starts_with(": ")) return false;
  rest.remove_prefix(2);
  if (!rest.starts_with('/')) return id == "manifest.type" && rest.starts_with("expected the manifest to be an object");
  const std::size_t end = rest.find(": ");
  return end != std::string_view::npos && rest.size() > end + 2;
}

/// What is wrong with how `input` is handled; nullopt when it is handled well.
inline std::optional<std::string> manifest_input_problem(std::string_view input) {
  const std::size_t nul = input.find('\0');
  const runtime::manifest_source source{std::string(input_name), std::string(input.substr(0, nul)), "/nonexistent"};
  std::vector<std::string> overrides;
  if (nul != std::string_view::npos) {
    std::string_view rest = input.substr(nul + 1);
    while (!rest.empty()) {
      const std::size_t end = std::min(rest.find('\n'), rest.size());
      overrides.emplace_back(rest.substr(0, end));
      rest.remove_prefix(std::min(end + 1, rest.size()));
    }
  }
  try {
    nlohmann::json doc = runtime::parse_manifest(source);
    for (const std::string& o : overrides) runtime::apply_override(doc, o);
    in_tree_plugins plugins;
    const runtime::manifest m = runtime::resolve_manifest(doc, source, plugins);
    // What the host writes: the resolved manifest as text.
    static_cast<void>(m.resolved.dump(2));
    if (m.variants.empty()) return "a manifest resolved with nothing to run";
  } catch (const runtime::user_error& e) {
    const std::string what = e.what();
    if (!known_id(e.id())) return fmt::format("unknown error id {}: {}", e.id(), what);
    const std::string head = "[imrl." + e.id() + "] ";
    const std::string_view named = e.id() == "manifest.override" ? "override '" : input_name;
    if (!what.starts_with(head + std::string(named)))
      return fmt::format("the message does not start by naming the {}: {}",
                         e.id() == "manifest.override" ? "override" : "file", what);
    if (!names_a_pointer(e.id(), std::string_view(what).substr(head.size() + named.size())))
      return fmt::format("the message does not name the JSON pointer of the value and what is wrong with it: {}",
                         what);
  } catch (const std::exception& e) {
    return fmt::format("an exception that is not a user_error: {}", e.what());
  }
  return std::nullopt;
}

} // namespace imrl::fuzz
