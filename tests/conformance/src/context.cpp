#include "context.hpp"

#include "check_world.hpp"
#include "describe.hpp"

#include <imrl/registry/registry.hpp>

#include <boost/dll/shared_library.hpp>
#include <fmt/format.h>

#include <algorithm>

namespace imrl::conformance::detail {

bool lists(std::span<const char* const> list, std::string_view capability) {
  return std::any_of(list.begin(), list.end(),
                     [&](const char* c) { return c != nullptr && capability == std::string_view(c); });
}

namespace {

using json = nlohmann::json;

/// Resolves the ids of a check's manifest: the plugin checked and the suite's stand-ins.
class check_resolver final : public runtime::plugin_resolver {
public:
  explicit check_resolver(std::vector<std::shared_ptr<const runtime::loaded_plugin>> plugins)
      : plugins_(std::move(plugins)) {}
  void append_search_path(const std::vector<std::filesystem::path>&) override {}
  [[nodiscard]] std::shared_ptr<const runtime::loaded_plugin> resolve(std::string_view id) override {
    for (const auto& p : plugins_)
      if (p->id() == id) return p;
    throw runtime::user_error("registry.unknown_id", fmt::format("no plugin has id {}", id));
  }

private:
  std::vector<std::shared_ptr<const runtime::loaded_plugin>> plugins_;
};

json component(std::string_view id, const json& params) { return {{"plugin", id}, {"params", params}}; }

} // namespace

child_outcome pass() { return {}; }

child_outcome fail(std::string expected, std::string actual, std::string cause) {
  child_outcome out;
  out.result.result = verdict::fail;
  out.result.expected = std::move(expected);
  out.result.actual = std::move(actual);
  out.result.cause = std::move(cause);
  return out;
}

child_outcome skip(std::string reason) {
  child_outcome out;
  out.result.result = verdict::skip;
  out.result.cause = std::move(reason);
  return out;
}

const plugin_descriptor& check_context::raw_descriptor() {
  if (raw_ != nullptr) return *raw_;
  auto library = std::make_shared<boost::dll::shared_library>();
  boost::dll::fs::error_code ec;
  library->load(path_, ec, boost::dll::load_mode::rtld_now);
  if (ec || !library->has(plugin_entry_symbol)) throw skipped("the library does not load (see plugin.load)");
  note_call("the entry function");
  const plugin_descriptor* d = nullptr;
  try {
    d = library->get_alias<const plugin_descriptor*()>(plugin_entry_symbol)();
  } catch (const std::exception&) {
    throw skipped("the library's entry throws (see plugin.load)");
  }
  if (d == nullptr ||
      runtime::compatibility_problem(d->abi_major, d->abi_minor, d->fingerprint, path_.string()).has_value())
    throw skipped("the library does not load (see plugin.load)");
  library_ = std::move(library);
  raw_ = d;
  return *raw_;
}

const runtime::loaded_plugin& check_context::plugin() {
  if (plugin_) return *plugin_;
  try {
    plugin_ = runtime::loaded_plugin::load(path_);
  } catch (const runtime::load_error& e) {
    throw skipped(fmt::format("the host's loader refuses the plugin: {}", e.what()));
  }
  return *plugin_;
}

bool check_context::needs(std::string_view capability) { return lists(raw_descriptor().needs, capability); }
bool check_context::provides(std::string_view capability) { return lists(raw_descriptor().provides, capability); }

void check_context::set_partner_environment(std::shared_ptr<const runtime::loaded_plugin> environment) {
  partner_environment_ = std::move(environment);
  default_params_.reset();
  partner_params_.reset();
}

runtime::manifest check_context::resolve(const json& given) {
  const runtime::loaded_plugin& tested = plugin();
  if (tested.kind() == plugin_kind::learner) prepare_learner_world();
  const auto world =
      partner_environment_ ? partner_environment_ : runtime::loaded_plugin::from_descriptor(check_world_descriptor());
  const auto learner = runtime::loaded_plugin::from_descriptor(check_learner_descriptor());
  json doc{{"name", "conformance"},
           {"steps", 1},
           {"seeds", 1},
           {"evaluation", {{"enabled", false}}},
           {"environment", component(world->id(), json::object())},
           {"learner", component(learner->id(), json::object())},
           {"motivation", json::array()}};
  switch (tested.kind()) {
  case plugin_kind::environment:
    doc["environment"] = component(tested.id(), given);
    break;
  case plugin_kind::learner:
    doc["learner"] = component(tested.id(), given);
    break;
  case plugin_kind::motivation:
    doc["motivation"].push_back(component(tested.id(), given));
    break;
  case plugin_kind::representation:
    doc["representation"] = component(tested.id(), given);
    break;
  }
  check_resolver resolver({plugin_, world, learner});
  runtime::manifest m = runtime::resolve_manifest(doc, runtime::manifest_source{"<conformance>", "", {}}, resolver);
  if (partner_environment_) partner_params_ = m.variants.front().environment.params;
  return m;
}

json check_context::params(const json& overrides) {
  const bool defaults = overrides.empty();
  if (defaults && default_params_) return *default_params_;
  if (!defaults) static_cast<void>(params()); // the given parameters alone must be valid first
  json given = options_.params.is_object() ? options_.params : json::object();
  given.merge_patch(overrides);
  runtime::manifest m;
  try {
    m = resolve(given);
  } catch (const runtime::user_error& e) {
    if (e.id() == "manifest.capability")
      throw skipped(fmt::format("the suite cannot meet what the plugin needs: {}", e.what()));
    if (defaults) throw invalid_params(e.what());
    throw;
  }
  const runtime::experiment& e = m.variants.front();
  json complete = plugin().kind() == plugin_kind::environment      ? e.environment.params
                  : plugin().kind() == plugin_kind::learner        ? e.learner.params
                  : plugin().kind() == plugin_kind::representation ? e.representation->params
                                                                   : e.motivation.front().params;
  if (defaults) default_params_ = complete;
  return complete;
}

void check_context::validate_params(const json& given) { resolve(given); }

void check_context::prepare_learner_world() {
  const plugin_descriptor& d = plugin().descriptor();
  if (d.needs.empty() || partner_environment_) return;
  std::vector<std::string> wanted;
  for (const char* c : d.needs)
    wanted.emplace_back(c);
  registry::registry reg(options_.environment_path);
  for (const registry::entry& e : reg.scan()) {
    if (e.status != registry::entry_status::ok || e.plugin->kind() != plugin_kind::environment) continue;
    const auto& offered = e.plugin->descriptor().provides;
    if (std::all_of(d.needs.begin(), d.needs.end(), [&](const char* c) { return lists(offered, c); })) {
      set_partner_environment(e.plugin);
      return;
    }
  }
  throw skipped(fmt::format("the learner needs {}, which the suite's check world does not provide and no "
                            "environment on the search path provides either",
                            join_and(wanted)));
}

std::shared_ptr<environment> check_context::make_learner_world() {
  prepare_learner_world();
  if (!partner_environment_) return std::make_shared<check_world>();
  if (!partner_params_) resolve(options_.params.is_object() ? options_.params : json::object());
  return partner_environment_->make_environment(*partner_params_);
}

} // namespace imrl::conformance::detail
