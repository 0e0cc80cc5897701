#include <imrl/runtime/loader.hpp>

#include <imrl/runtime/elf_check.hpp>

#include "sdk_1_0.hpp"

#include <boost/dll/shared_library.hpp>
#include <dlfcn.h>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <set>
#include <type_traits>

namespace imrl::runtime {

namespace {

std::string_view text_of(const char* s) { return s != nullptr ? std::string_view(s) : std::string_view(); }

bool abi_compatible(std::uint32_t abi_major, std::uint32_t abi_minor) {
  return abi_major == IMRL_ABI_MAJOR && abi_minor <= IMRL_ABI_MINOR;
}

std::string range_text(double min, double max) {
  return fmt::format("[{}, {}]", min, max);
}

std::optional<std::string> default_problem(const param_spec& p) {
  if (text_of(p.default_json).empty()) return "no default";
  const auto value = nlohmann::json::parse(p.default_json, nullptr, false);
  if (value.is_discarded()) return fmt::format("default '{}' is not valid JSON", p.default_json);
  const std::string shown = value.dump();
  switch (p.type) {
  case param_type::real:
  case param_type::integer: {
    const bool integer = p.type == param_type::integer;
    if (integer ? !value.is_number_integer() : !value.is_number())
      return fmt::format("default {} is not {}", shown, integer ? "an integer" : "a number");
    const auto number = value.get<double>();
    if (number < p.min || number > p.max) return fmt::format("default {} is outside {}", shown, range_text(p.min, p.max));
    return std::nullopt;
  }
  case param_type::boolean:
    if (!value.is_boolean()) return fmt::format("default {} is not true or false", shown);
    return std::nullopt;
  case param_type::string: {
    if (!value.is_string()) return fmt::format("default {} is not a string", shown);
    const std::string_view choices = text_of(p.choices);
    if (choices.empty()) return std::nullopt;
    const auto& chosen = value.get_ref<const std::string&>();
    for (std::size_t start = 0;;) {
      const std::size_t bar = choices.find('|', start);
      if (choices.substr(start, bar - start) == chosen) return std::nullopt;
      if (bar == std::string_view::npos) break;
      start = bar + 1;
    }
    return fmt::format("default {} is not one of {}", shown, choices);
  }
  case param_type::array:
    if (!value.is_array()) return fmt::format("default {} is not an array", shown);
    return std::nullopt;
  case param_type::object:
    if (!value.is_object()) return fmt::format("default {} is not an object", shown);
    return std::nullopt;
  }
  return std::nullopt;
}

std::optional<std::string> param_problem(const param_spec& p) {
  if (static_cast<std::uint32_t>(p.type) > static_cast<std::uint32_t>(param_type::object))
    return fmt::format("unknown type {}", static_cast<std::uint32_t>(p.type));
  if ((p.type == param_type::real || p.type == param_type::integer) && !(p.min <= p.max))
    return fmt::format("empty range {}", range_text(p.min, p.max));
  return default_problem(p);
}

std::optional<std::string> capability_problem(std::span<const char* const> list, std::string_view field) {
  for (std::size_t i = 0; i < list.size(); ++i)
    if (text_of(list[i]).empty()) return fmt::format("{} entry #{} is empty", field, i + 1);
  return std::nullopt;
}

std::string dl_reason(const std::string& where, const boost::dll::fs::error_code& ec) {
  const char* reason = dlerror();
  if (reason == nullptr) return ec.message();
  // dlerror names the file first; the sentence already does.
  std::string_view text = reason;
  if (text.starts_with(where) && text.substr(where.size()).starts_with(": ")) text.remove_prefix(where.size() + 2);
  return std::string(text);
}

/// The sentence for a dynamic linker's `reason` that names a library the plugin needs and that is
/// not there ("libx.so: cannot open shared object file: ...") or a symbol none of its libraries
/// defines; nullopt for any other reason.
std::optional<std::string> missing_dependency(std::string_view reason) {
  constexpr std::string_view not_found = ": cannot open shared object file";
  if (const std::size_t at = reason.find(not_found); at != std::string_view::npos && at > 0)
    return fmt::format("it needs {}, which the dynamic linker cannot find: install it, or add its folder to "
                       "LD_LIBRARY_PATH (`ldd` on the plugin lists what is missing)",
                       reason.substr(0, at));
  constexpr std::string_view undefined = "undefined symbol: ";
  if (const std::size_t at = reason.find(undefined); at != std::string_view::npos)
    return fmt::format("it uses symbol {}, which none of the libraries it was linked against defines (built against "
                       "another version of one?): rebuild it against the libraries installed here",
                       reason.substr(at + undefined.size()));
  return std::nullopt;
}

std::shared_ptr<const loaded_plugin> checked(std::shared_ptr<void> library, const plugin_descriptor* d,
                                             std::filesystem::path path, const std::string& what) {
  if (d == nullptr)
    throw load_error("loader.bad_descriptor",
                     fmt::format("plugin '{}' has a bad descriptor: its entry returned none", what));
  // These three fields keep their place in every ABI version; nothing else may be read until
  // they say the rest has the layout this host expects.
  const std::uint32_t abi_major = d->abi_major;
  const std::uint32_t abi_minor = d->abi_minor;
  const build_fingerprint fingerprint = d->fingerprint;
  if (auto problem = compatibility_problem(abi_major, abi_minor, fingerprint, what))
    throw load_error(abi_compatible(abi_major, abi_minor) ? "loader.fingerprint_mismatch" : "loader.abi_mismatch",
                     *problem);
  // A 1.0 descriptor ends before the 1.1 fields: only its own fields are read.
  const plugin_descriptor copy =
      abi_minor == 0 ? sdk_1_0::upgraded(*reinterpret_cast<const sdk_1_0::plugin_descriptor*>(d)) : *d;
  if (auto problem = descriptor_problem(copy)) {
    std::string declared = valid_plugin_id(text_of(copy.id)) ? std::string(copy.id) : std::string();
    throw load_error("loader.bad_descriptor", fmt::format("plugin '{}' has a bad descriptor: {}", what, *problem),
                     std::move(declared));
  }
  return std::make_shared<loaded_plugin>(std::move(library), copy, std::move(path));
}

/// Shares `object` with a deleter that holds `owner`, so the library that holds the object's code
/// stays loaded until the object is gone; an object of a 1.0 plugin in its adapter.
template <class T>
std::shared_ptr<T> holding_plugin(std::unique_ptr<T> object, std::shared_ptr<const loaded_plugin> owner) {
  if (!object) throw plugin_error(std::string(owner->id()), "create", "the factory returned no object");
  if constexpr (!std::is_same_v<T, representation>) {
    if (owner->descriptor().abi_minor == 0) object = sdk_1_0::adapted(std::move(object));
  }
  return std::shared_ptr<T>(object.release(), [owner = std::move(owner)](T* p) mutable {
    delete p; // runs the destructor, which is code in the library: before letting the library go
    owner.reset();
  });
}

load_error no_entry(const std::string& where) {
  return load_error("loader.no_entry", fmt::format("library '{}' exports no {} symbol: it was not built with IMRL_PLUGIN",
                                                   where, plugin_entry_symbol));
}

} // namespace

bool valid_plugin_id(std::string_view id) {
  const auto allowed = [](char c) { return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-' || c == '_'; };
  const std::size_t slash = id.find('/');
  if (slash == std::string_view::npos || slash == 0) return false;
  const std::string_view space = id.substr(0, slash);
  const std::string_view name = id.substr(slash + 1);
  if (!std::all_of(space.begin(), space.end(), allowed) || !std::all_of(name.begin(), name.end(), allowed)) return false;
  const std::size_t v = name.rfind("-v");
  if (v == std::string_view::npos || v == 0) return false;
  const std::string_view number = name.substr(v + 2);
  return !number.empty() && std::all_of(number.begin(), number.end(), [](char c) { return c >= '0' && c <= '9'; });
}

std::optional<std::string> compatibility_problem(std::uint32_t abi_major, std::uint32_t abi_minor,
                                                 const build_fingerprint& fingerprint, std::string_view what) {
  if (!abi_compatible(abi_major, abi_minor))
    return fmt::format("plugin '{}' was built for plugin ABI {}.{} but this host speaks ABI {}.{}: "
                       "rebuild it against this SDK",
                       what, abi_major, abi_minor, IMRL_ABI_MAJOR, IMRL_ABI_MINOR);
  struct field {
    std::string_view name;
    const char* plugin;
    const char* host;
  };
  const build_fingerprint& host = this_build_fingerprint;
  const std::array fields{field{"compiler", fingerprint.compiler, host.compiler},
                          field{"stdlib", fingerprint.stdlib, host.stdlib},
                          field{"cxx_standard", fingerprint.cxx_standard, host.cxx_standard},
                          field{"json_abi", fingerprint.json_abi, host.json_abi}};
  for (const field& f : fields) {
    const std::string_view plugin = text_of(f.plugin);
    if (plugin != f.host)
      return fmt::format("plugin '{}' was built with {} {} but this host uses {}: rebuild it with the host's toolchain",
                         what, f.name, plugin.empty() ? "(none)" : plugin, f.host);
  }
  return std::nullopt;
}

std::optional<std::string> descriptor_problem(const plugin_descriptor& d) {
  const auto kind = static_cast<std::uint32_t>(d.kind);
  if (kind < static_cast<std::uint32_t>(plugin_kind::environment) ||
      kind > static_cast<std::uint32_t>(plugin_kind::representation))
    return fmt::format("kind {} is not environment (1), learner (2), motivation (3) or representation (4)", kind);
  if (d.kind == plugin_kind::representation && d.abi_minor < 1)
    return fmt::format("kind is representation, which ABI {}.{} does not have (representations came with ABI 1.1)",
                       d.abi_major, d.abi_minor);
  if (!valid_plugin_id(text_of(d.id)))
    return fmt::format("id '{}' is not of the form namespace/name-vN (lowercase letters, digits, '-' and '_')",
                       text_of(d.id));
  if (text_of(d.version).empty()) return "version is empty";
  const std::string_view summary = text_of(d.summary);
  if (summary.empty()) return "summary is empty";
  if (summary.find('\n') != std::string_view::npos) return "summary is more than one line";

  std::set<std::string_view> names;
  for (std::size_t i = 0; i < d.params.size(); ++i) {
    const param_spec& p = d.params[i];
    const std::string_view name = text_of(p.name);
    if (name.empty()) return fmt::format("parameter #{} has no name", i + 1);
    if (!names.insert(name).second) return fmt::format("parameter '{}' is declared twice", name);
    if (auto problem = param_problem(p)) return fmt::format("parameter '{}': {}", name, *problem);
  }
  constexpr std::uint32_t known_parts =
      observation_parts::state_ids | observation_parts::dense_features | observation_parts::sparse_features;
  if ((d.reads & ~known_parts) != 0)
    return fmt::format("reads has bits {:#x}, which name no observation part (state_ids 1, dense_features 2, "
                       "sparse_features 4)",
                       d.reads & ~known_parts);
  if ((d.yields & ~known_parts) != 0)
    return fmt::format("yields has bits {:#x}, which name no observation part (state_ids 1, dense_features 2, "
                       "sparse_features 4)",
                       d.yields & ~known_parts);
  if ((d.kind == plugin_kind::environment || d.kind == plugin_kind::representation) && d.yields == 0)
    return fmt::format("kind is {} but yields is empty: it must yield state ids, dense features or sparse features",
                       to_string(d.kind));
  if (auto problem = capability_problem(d.provides, "provides")) return problem;
  if (auto problem = capability_problem(d.needs, "needs")) return problem;

  struct factory {
    plugin_kind kind;
    std::string_view name;
    bool set;
  };
  const std::array factories{
      factory{plugin_kind::environment, "make_environment", d.make_environment != nullptr},
      factory{plugin_kind::learner, "make_learner", d.make_learner != nullptr},
      factory{plugin_kind::motivation, "make_motivation", d.make_motivation != nullptr},
      factory{plugin_kind::representation, "make_representation", d.make_representation != nullptr}};
  for (const factory& f : factories) {
    if (f.kind == d.kind && !f.set) return fmt::format("kind is {} but {} is not set", to_string(d.kind), f.name);
    if (f.kind != d.kind && f.set) return fmt::format("kind is {} but {} is also set", to_string(d.kind), f.name);
  }
  return std::nullopt;
}

void loaded_plugin::inspect(const std::filesystem::path& path) {
  const std::string where = path.string();
  if (auto problem = check_elf_file(path))
    throw load_error(problem->id, fmt::format("cannot load '{}' as a shared library: {}", where, problem->reason));
  if (elf_defines_dynamic_symbol(path, plugin_entry_symbol) == false) throw no_entry(where);
}

std::shared_ptr<const loaded_plugin> loaded_plugin::load(const std::filesystem::path& path) {
  const std::string where = path.string();
  inspect(path);
  auto library = std::make_shared<boost::dll::shared_library>();
  boost::dll::fs::error_code ec;
  // Bind every symbol now, so a library that cannot work fails here rather than mid-run.
  library->load(path, ec, boost::dll::load_mode::rtld_now);
  if (ec) {
    const std::string reason = dl_reason(where, ec);
    if (auto missing = missing_dependency(reason)) throw load_error("loader.missing_dependency", fmt::format("cannot load '{}': {}", where, *missing));
    throw load_error("loader.not_a_library", fmt::format("cannot load '{}' as a shared library: {}", where, reason));
  }
  if (!library->has(plugin_entry_symbol)) throw no_entry(where); // a library whose file could not tell
  auto& entry = library->get_alias<const plugin_descriptor*()>(plugin_entry_symbol);
  const plugin_descriptor* d = nullptr;
  try {
    d = entry();
  } catch (const std::exception& e) {
    throw load_error("loader.entry_threw", fmt::format("plugin '{}' threw from its entry: {}", where, e.what()));
  } catch (...) {
    throw load_error("loader.entry_threw",
                     fmt::format("plugin '{}' threw from its entry an exception that is not a std::exception", where));
  }
  return checked(std::move(library), d, path, where);
}

std::shared_ptr<const loaded_plugin> loaded_plugin::from_descriptor(const plugin_descriptor& d,
                                                                    std::filesystem::path origin) {
  const std::string what = origin.empty() ? std::string("<linked in>") : origin.string();
  return checked(nullptr, &d, std::move(origin), what);
}

namespace {

void require_kind(const loaded_plugin& plugin, plugin_kind wanted) {
  if (plugin.kind() != wanted)
    throw user_error("loader.wrong_kind", "plugin " + kind_mismatch(plugin.id(), plugin.kind(), wanted));
}

} // namespace

std::shared_ptr<environment> loaded_plugin::make_environment(const nlohmann::json& params) const {
  require_kind(*this, plugin_kind::environment);
  return holding_plugin(guarded(id(), "create", -1, [&] { return descriptor_.make_environment(params); }),
                        shared_from_this());
}

std::shared_ptr<learner> loaded_plugin::make_learner(const nlohmann::json& params, const learner_context& ctx) const {
  require_kind(*this, plugin_kind::learner);
  return holding_plugin(guarded(id(), "create", -1, [&] { return descriptor_.make_learner(params, ctx); }),
                        shared_from_this());
}

std::shared_ptr<motivation> loaded_plugin::make_motivation(const nlohmann::json& params,
                                                           const motivation_context& ctx) const {
  require_kind(*this, plugin_kind::motivation);
  return holding_plugin(guarded(id(), "create", -1, [&] { return descriptor_.make_motivation(params, ctx); }),
                        shared_from_this());
}

std::shared_ptr<representation> loaded_plugin::make_representation(const nlohmann::json& params,
                                                                   const representation_context& ctx) const {
  require_kind(*this, plugin_kind::representation);
  return holding_plugin(guarded(id(), "create", -1, [&] { return descriptor_.make_representation(params, ctx); }),
                        shared_from_this());
}

plugin_error::plugin_error(std::string plugin_id, std::string call, const std::string& what, std::int64_t step)
    : user_error("plugin.exception",
                 step >= 0 ? fmt::format("plugin {} threw from {}() at step {}: {}", plugin_id, call, step, what)
                           : fmt::format("plugin {} threw from {}(): {}", plugin_id, call, what)),
      plugin_id_(std::move(plugin_id)), call_(std::move(call)) {}

std::string kind_mismatch(std::string_view id, plugin_kind is, plugin_kind wanted) {
  const auto with_article = [](plugin_kind kind) {
    const std::string_view name = to_string(kind);
    return fmt::format("{} {}", std::string_view("aeiou").find(name.front()) != std::string_view::npos ? "an" : "a",
                       name);
  };
  return fmt::format("{} is {} plugin, not {} plugin", id, with_article(is), with_article(wanted));
}

} // namespace imrl::runtime
