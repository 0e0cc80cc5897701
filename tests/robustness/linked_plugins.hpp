#pragma once
// A resolver over plugins linked into the test: the faulty world, q-learning, count novelty.

#include "faulty_world.hpp"

#include <imrl/runtime/manifest.hpp>
#include <imrl/runtime/resolver.hpp>

#include <count_novelty.hpp>
#include <q_learning.hpp>

#include <map>
#include <string>

namespace imrl::test {

class linked_plugins final : public runtime::plugin_resolver {
public:
  linked_plugins() {
    for (const plugin_descriptor* d :
         {&faulty_world_descriptor(), &q_learning::descriptor(), &count_novelty::descriptor()})
      plugins_.emplace(d->id, runtime::loaded_plugin::from_descriptor(*d));
  }
  void append_search_path(const std::vector<std::filesystem::path>&) override {}
  std::shared_ptr<const runtime::loaded_plugin> resolve(std::string_view id) override {
    const auto found = plugins_.find(std::string(id));
    if (found == plugins_.end()) throw runtime::user_error("registry.unknown_id", "no plugin " + std::string(id));
    return found->second;
  }

private:
  std::map<std::string, std::shared_ptr<const runtime::loaded_plugin>> plugins_;
};

/// A small experiment over the faulty world: `variants` is the manifest's variants object.
inline nlohmann::json faulty_manifest(const nlohmann::json& variants, std::int64_t steps = 2000, int seeds = 2) {
  return {{"name", "faulty"},
          {"environment", {{"plugin", "test/faulty-world-v1"}, {"params", {{"size", 6}}}}},
          {"learner", {{"plugin", "imrl/q-learning-v1"}, {"params", {{"alpha", 0.2}, {"epsilon", 0.2}}}}},
          {"motivation", {{{"plugin", "imrl/count-novelty-v1"}, {"params", {{"beta", 0.1}}}, {"weight", 0.5}}}},
          {"steps", steps},
          {"seeds", {{"count", seeds}, {"root", 11}}},
          {"evaluation", {{"every", 250}, {"horizon", 20}}},
          {"variants", variants}};
}

/// `doc` resolved over the linked-in plugins, writing to `output`.
inline runtime::manifest resolve_linked(nlohmann::json doc, const std::filesystem::path& output) {
  doc["output"] = output.string();
  linked_plugins plugins;
  const runtime::manifest_source source{"faulty.json", doc.dump(2), std::filesystem::current_path()};
  return runtime::resolve_manifest(doc, source, plugins);
}

} // namespace imrl::test
