// The checks every plugin takes: loading, exports, descriptor, id, parameters, lifecycle.
#include "checks.hpp"
#include "describe.hpp"
#include "exports.hpp"
#include "workloads.hpp"

#include <imrl/runtime/elf_check.hpp>
#include <imrl/runtime/loader.hpp>

#include <boost/dll/shared_library.hpp>
#include <dlfcn.h>
#include <fmt/format.h>
#include <malloc.h>

#if defined(__SANITIZE_ADDRESS__)
#define IMRL_CONFORMANCE_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define IMRL_CONFORMANCE_ASAN 1
#endif
#endif
#ifdef IMRL_CONFORMANCE_ASAN
#include <sanitizer/allocator_interface.h>
#endif

#include <algorithm>
#include <barrier>
#include <cmath>
#include <set>
#include <thread>

namespace imrl::conformance::detail {

namespace {

using json = nlohmann::json;

std::string_view text_of(const char* s) { return s != nullptr ? std::string_view(s) : std::string_view(); }

bool all_of(std::string_view s, bool (*allowed)(char)) { return std::all_of(s.begin(), s.end(), allowed); }
bool digit(char c) { return c >= '0' && c <= '9'; }
bool lower_digit_dash(char c) { return (c >= 'a' && c <= 'z') || digit(c) || c == '-' || c == '_'; }
bool identifier_char(char c) { return (c >= 'a' && c <= 'z') || digit(c) || c == '_'; }
bool build_char(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || digit(c) || c == '-' || c == '.'; }

/// MAJOR.MINOR.PATCH with an optional -pre-release and +build (semver.org).
bool semantic_version(std::string_view v) {
  const std::size_t suffix = v.find_first_of("-+");
  if (suffix != std::string_view::npos) {
    if (suffix + 1 == v.size() || !all_of(v.substr(suffix + 1), [](char c) { return build_char(c) || c == '+'; }))
      return false;
    v = v.substr(0, suffix);
  }
  int parts = 0;
  for (std::size_t start = 0; start <= v.size(); ++parts) {
    const std::size_t dot = std::min(v.find('.', start), v.size());
    const std::string_view part = v.substr(start, dot - start);
    if (part.empty() || !all_of(part, digit) || (part.size() > 1 && part[0] == '0')) return false;
    start = dot + 1;
  }
  return parts == 3;
}

/// "imrl.predictor", "imrl.skill-policy", "mylab.walls/2": dotted lowercase words, an optional /N.
bool capability_name(std::string_view c) {
  if (const std::size_t slash = c.find('/'); slash != std::string_view::npos) {
    if (slash + 1 == c.size() || !all_of(c.substr(slash + 1), digit)) return false;
    c = c.substr(0, slash);
  }
  int words = 0;
  for (std::size_t start = 0; start <= c.size(); ++words) {
    const std::size_t dot = std::min(c.find('.', start), c.size());
    const std::string_view word = c.substr(start, dot - start);
    if (word.empty() || !all_of(word, lower_digit_dash)) return false;
    start = dot + 1;
  }
  return words >= 2;
}

bool parameter_name(std::string_view n) { return !n.empty() && !digit(n[0]) && all_of(n, identifier_char); }

std::string id_problem(std::string_view id) {
  const std::size_t slash = id.find('/');
  if (id.empty()) return "the id is empty";
  if (slash == std::string_view::npos || slash == 0) return fmt::format("'{}' has no namespace/ part", id);
  const auto bad = std::find_if(id.begin(), id.end(), [](char c) { return c != '/' && !lower_digit_dash(c); });
  if (bad != id.end() || id.find('/', slash + 1) != std::string_view::npos)
    return fmt::format("'{}' has the character '{}', which ids do not allow", id, bad != id.end() ? *bad : '/');
  return fmt::format("'{}' does not end in a version suffix -vN such as -v1", id);
}

std::vector<std::string> split_choices(std::string_view choices) {
  std::vector<std::string> out;
  if (choices.empty()) return out;
  for (std::size_t start = 0;;) {
    const std::size_t bar = choices.find('|', start);
    out.emplace_back(choices.substr(start, bar - start));
    if (bar == std::string_view::npos) return out;
    start = bar + 1;
  }
}

std::optional<std::string> default_problem(const param_spec& p) {
  if (static_cast<std::uint32_t>(p.type) > static_cast<std::uint32_t>(param_type::object))
    return fmt::format("its type {} is not one of param_type's", static_cast<std::uint32_t>(p.type));
  if ((p.type == param_type::real || p.type == param_type::integer) && !(p.min <= p.max))
    return fmt::format("its range [{}, {}] is empty", p.min, p.max);
  const std::vector<std::string> choices = split_choices(text_of(p.choices));
  if (std::any_of(choices.begin(), choices.end(), [](const std::string& c) { return c.empty(); }))
    return fmt::format("its choices '{}' include an empty one", text_of(p.choices));
  if (text_of(p.default_json).empty()) return "it has no default";
  const auto value = json::parse(p.default_json, nullptr, false);
  if (value.is_discarded()) return fmt::format("its default '{}' is not JSON", p.default_json);
  switch (p.type) {
  case param_type::real:
  case param_type::integer: {
    const bool integer = p.type == param_type::integer;
    if (integer ? !value.is_number_integer() : !value.is_number())
      return fmt::format("its default {} is not {}", value.dump(), integer ? "an integer" : "a number");
    const auto number = value.get<double>();
    if (number < p.min || number > p.max)
      return fmt::format("its default {} is outside its range [{}, {}]", value.dump(), p.min, p.max);
    return std::nullopt;
  }
  case param_type::boolean:
    if (!value.is_boolean()) return fmt::format("its default {} is not true or false", value.dump());
    return std::nullopt;
  case param_type::string:
    if (!value.is_string()) return fmt::format("its default {} is not a string", value.dump());
    if (!choices.empty() && std::find(choices.begin(), choices.end(), value.get<std::string>()) == choices.end())
      return fmt::format("its default {} is not one of its choices {}", value.dump(), text_of(p.choices));
    return std::nullopt;
  case param_type::array:
    if (!value.is_array()) return fmt::format("its default {} is not an array", value.dump());
    return std::nullopt;
  case param_type::object:
    if (!value.is_object()) return fmt::format("its default {} is not an object", value.dump());
    return std::nullopt;
  }
  return std::nullopt;
}

/// `x` as an integer, when it is one that std::int64_t holds.
std::optional<std::int64_t> as_integer(double x) {
  constexpr double limit = 9.2e18; // just below 2^63
  if (!(x > -limit && x < limit) || x != std::floor(x)) return std::nullopt;
  return static_cast<std::int64_t>(x);
}

/// Values that `p`'s schema refuses: of another type, just outside its range, not a choice.
std::vector<json> values_refused_by_schema(const param_spec& p) {
  std::vector<json> values;
  const auto beyond = [](double bound, double direction) {
    return bound + direction * std::max(1.0, std::fabs(bound));
  };
  switch (p.type) {
  case param_type::real:
    values.emplace_back("text");
    if (std::isfinite(p.min)) values.emplace_back(beyond(p.min, -1));
    if (std::isfinite(p.max)) values.emplace_back(beyond(p.max, 1));
    break;
  case param_type::integer:
    values.emplace_back("text");
    values.emplace_back(std::isfinite(p.min) ? p.min + 0.5 : 0.5);
    if (const auto below = as_integer(std::floor(p.min))) values.emplace_back(*below - 1);
    if (const auto above = as_integer(std::ceil(p.max))) values.emplace_back(*above + 1);
    break;
  case param_type::boolean:
    values.emplace_back("yes");
    values.emplace_back(1);
    break;
  case param_type::string:
    values.emplace_back(42);
    if (!text_of(p.choices).empty()) values.emplace_back("not-one-of-the-choices");
    break;
  case param_type::array:
    values.emplace_back("text");
    break;
  case param_type::object:
    values.emplace_back("text");
    values.emplace_back(json::array());
    break;
  }
  return values;
}

/// Arrays that are not what any array parameter means: the plugin checks its arrays itself.
const std::vector<json>& malformed_arrays() {
  static const std::vector<json> arrays{json::parse("[null]"), json::parse(R"(["?"])"), json::parse("[[]]"),
                                        json::parse(R"([{"?": 1}])"), json::parse("[-1e300]")};
  return arrays;
}

/// Objects that are not what any object parameter means: the plugin checks its objects itself.
const std::vector<json>& malformed_objects() {
  static const std::vector<json> objects{json::parse(R"({"?": 1})"), json::parse(R"({"": null})"),
                                         json::parse(R"({"?": [[]]})")};
  return objects;
}

/// The values at the edges of what `p`'s schema allows, other than its default.
std::vector<json> edge_values(const param_spec& p) {
  std::vector<json> values;
  const json fallback = json::parse(text_of(p.default_json).empty() ? "null" : p.default_json, nullptr, false);
  switch (p.type) {
  case param_type::real:
    for (double bound : {p.min, p.max})
      if (std::isfinite(bound)) values.emplace_back(bound);
    break;
  case param_type::integer:
    for (double bound : {p.min, p.max})
      if (const auto integer = as_integer(bound)) values.emplace_back(*integer);
    break;
  case param_type::boolean:
    values.emplace_back(!(fallback.is_boolean() && fallback.get<bool>()));
    break;
  case param_type::string:
    for (const std::string& c : split_choices(text_of(p.choices)))
      values.emplace_back(c);
    break;
  case param_type::array:
  case param_type::object:
    break;
  }
  values.erase(std::remove(values.begin(), values.end(), fallback), values.end());
  return values;
}

std::string with(const char* name, const json& value) { return json{{name, value}}.dump(); }

std::string first_few(const std::vector<std::string>& items, std::size_t shown) {
  std::vector<std::string> head(items.begin(),
                                items.begin() + static_cast<std::ptrdiff_t>(std::min(shown, items.size())));
  std::string text = fmt::format("{}", fmt::join(head, "; "));
  if (items.size() > shown) text += fmt::format("; and {} more", items.size() - shown);
  return text;
}

/// Bytes handed out by the allocator and not yet given back, in this process: glibc's count, or
/// AddressSanitizer's when it has replaced the allocator.
std::size_t bytes_in_use() {
#ifdef IMRL_CONFORMANCE_ASAN
  return __sanitizer_get_current_allocated_bytes();
#else
  const struct mallinfo2 info = ::mallinfo2();
  return info.uordblks + info.hblkhd;
#endif
}

/// Two runs of the same workload from the same seed: whether the plugin repeats itself, which
/// the independence and thread checks need in order to judge anything by repeating a run.
bool repeats_itself(check_context& ctx, const json& params, std::uint64_t seed, std::int64_t steps,
                    std::uint64_t& value) {
  auto first = make_workload(ctx, params, seed);
  first->advance(steps);
  auto second = make_workload(ctx, params, seed);
  second->advance(steps);
  value = first->value();
  return first->value() == second->value();
}

std::string not_repeatable(plugin_kind kind) {
  return fmt::format("the plugin does not repeat a run from the same seed (see {}.determinism), and independence "
                     "is judged by repeating runs",
                     to_string(kind));
}

} // namespace

child_outcome plugin_load(check_context& ctx) {
  constexpr const char* expected = "the library loads with every symbol bound, exports imrl_plugin_entry, and "
                                   "declares this host's plugin ABI and build fingerprint";
  // As the host does: a truncated library or one for another machine is named before the dynamic
  // linker maps it, which would die of SIGBUS or say "No such file or directory".
  if (auto problem = runtime::check_elf_file(ctx.path()))
    return fail(expected, fmt::format("[imrl.{}] {}", problem->id, problem->reason),
                "the file is damaged (a copy or build that did not finish) or built for another machine: "
                "rebuild it here");
  boost::dll::shared_library library;
  boost::dll::fs::error_code ec;
  note_call("dlopen()");
  library.load(ctx.path(), ec, boost::dll::load_mode::rtld_now);
  if (ec) {
    const char* reason = ::dlerror();
    return fail(expected, fmt::format("the dynamic linker refuses it: {}", reason != nullptr ? reason : ec.message()),
                "it is not a shared library for this machine, or a library it needs is missing or lacks a "
                "symbol it uses (ldd -r on the file shows which)");
  }
  if (!library.has(plugin_entry_symbol))
    return fail(expected, fmt::format("it exports no {} symbol", plugin_entry_symbol),
                "its source lacks IMRL_PLUGIN(descriptor), or this is some other library");
  note_call("the entry function");
  const plugin_descriptor* d = nullptr;
  try {
    d = library.get_alias<const plugin_descriptor*()>(plugin_entry_symbol)();
  } catch (const std::exception& e) {
    return fail(expected, fmt::format("its entry function threw {}", describe_exception(e)),
                "building the descriptor throws: look at the initialiser of the descriptor's static variable");
  }
  if (d == nullptr)
    return fail(expected, "its entry function returned no descriptor (a null pointer)",
                "IMRL_PLUGIN must be given a descriptor with static storage");
  if (auto problem = runtime::compatibility_problem(d->abi_major, d->abi_minor, d->fingerprint, ctx.path().string()))
    return fail(expected, *problem,
                "it was built against another version of the SDK or with another toolchain: rebuild it with "
                "find_package(imrl) pointing at this installation");
  child_outcome out = pass();
  out.extra["id"] = std::string(text_of(d->id));
  const auto kind = static_cast<std::uint32_t>(d->kind);
  if (kind >= static_cast<std::uint32_t>(plugin_kind::environment) &&
      kind <= static_cast<std::uint32_t>(plugin_kind::representation))
    out.extra["kind"] = kind;
  return out;
}

child_outcome plugin_exports(check_context& ctx) {
  static_cast<void>(ctx.raw_descriptor());
  std::vector<std::string> others;
  // Symbols that sanitizer instrumentation adds are the instrumentation's, not the plugin's.
  const auto instrumentation = [](std::string_view n) {
    return n.starts_with("__asan") || n.starts_with("___asan") || n.starts_with("__odr_asan") ||
           n.starts_with("__ubsan") || n.starts_with("__sancov");
  };
  for (const exported_symbol& s : exported_symbols(ctx.path()))
    if (s.name != plugin_entry_symbol && !instrumentation(s.name)) others.push_back(demangle(s.name.c_str()));
  if (others.empty()) return pass();
  return fail("the library exports only imrl_plugin_entry (hidden visibility, as imrl_add_plugin builds it)",
              fmt::format("it also exports {} other symbol{}: {}", others.size(), others.size() == 1 ? "" : "s",
                          first_few(others, 6)),
              "it was not built with imrl_add_plugin (hidden visibility and a version script that exports the "
              "entry alone), or code marks symbols visible; an exported symbol can take the place of the host's "
              "or another library's of the same name");
}

child_outcome plugin_descriptor_fields(check_context& ctx) {
  const plugin_descriptor& d = ctx.raw_descriptor();
  std::vector<std::string> problems;
  const auto kind = static_cast<std::uint32_t>(d.kind);
  // Fields after make_motivation exist from ABI 1.1 on: a 1.0 descriptor ends before them.
  const bool has_1_1_fields = d.abi_minor >= 1;
  const bool known_kind = kind >= 1 && kind <= (has_1_1_fields ? 4U : 3U);
  if (!known_kind)
    problems.push_back(fmt::format("kind is {}, not environment (1), learner (2), motivation (3) or representation "
                                   "(4, from ABI 1.1)",
                                   kind));
  if (!semantic_version(text_of(d.version)))
    problems.push_back(
        fmt::format("version '{}' is not a semantic version MAJOR.MINOR.PATCH such as 1.0.0", text_of(d.version)));
  const std::string_view summary = text_of(d.summary);
  if (summary.empty()) problems.emplace_back("summary is empty");
  if (summary.find('\n') != std::string_view::npos) problems.emplace_back("summary is more than one line");
  if (known_kind) {
    const std::array<std::pair<plugin_kind, bool>, 4> factories{
        {{plugin_kind::environment, d.make_environment != nullptr},
         {plugin_kind::learner, d.make_learner != nullptr},
         {plugin_kind::motivation, d.make_motivation != nullptr},
         {plugin_kind::representation, has_1_1_fields && d.make_representation != nullptr}}};
    for (const auto& [k, set] : factories) {
      if (k == d.kind && !set)
        problems.push_back(fmt::format("kind is {} but make_{} is not set", to_string(k), to_string(k)));
      if (k != d.kind && set)
        problems.push_back(fmt::format("kind is {} but make_{} is set too", to_string(d.kind), to_string(k)));
    }
  }
  std::set<std::string_view> names;
  for (std::size_t i = 0; i < d.params.size(); ++i) {
    const param_spec& p = d.params[i];
    const std::string_view name = text_of(p.name);
    if (!parameter_name(name))
      problems.push_back(fmt::format("parameter #{} is named '{}'; names are lowercase letters, digits and '_', not "
                                     "starting with a digit",
                                     i + 1, name));
    else if (!names.insert(name).second)
      problems.push_back(fmt::format("parameter '{}' is declared twice", name));
    if (text_of(p.description).empty()) problems.push_back(fmt::format("parameter '{}' has no description", name));
  }
  for (const auto& [field, list] : {std::pair{"provides", d.provides}, std::pair{"needs", d.needs}})
    for (const char* c : list)
      if (!capability_name(text_of(c)))
        problems.push_back(
            fmt::format("{} lists '{}', which is not a capability name such as imrl.predictor", field, text_of(c)));
  if (problems.empty()) return pass();
  return fail("every descriptor field present and well-formed: a known kind, a semantic version, a one-line "
              "summary, the factory of its kind and no other, named and described parameters, capability names "
              "such as imrl.predictor",
              first_few(problems, 8),
              "the descriptor's initialiser leaves a field empty or malformed; `imrl describe` shows what the host "
              "reads");
}

child_outcome plugin_id(check_context& ctx) {
  const std::string_view id = text_of(ctx.raw_descriptor().id);
  if (runtime::valid_plugin_id(id)) return pass();
  return fail("an id namespace/name-vN of lowercase letters, digits, '-' and '_', such as mylab/event-bonus-v1",
              id_problem(id),
              "manifests name plugins by id, and the -vN suffix changes whenever the plugin's behaviour does, so "
              "that an old manifest keeps its meaning");
}

child_outcome params_defaults(check_context& ctx) {
  std::vector<std::string> problems;
  for (const param_spec& p : ctx.raw_descriptor().params)
    if (auto problem = default_problem(p))
      problems.push_back(fmt::format("parameter '{}': {}", text_of(p.name), *problem));
  if (problems.empty()) return pass();
  return fail("every parameter's default is JSON of its type, inside its own range and among its own choices",
              first_few(problems, 8),
              "the schema and the default disagree: a typo in default_json, a range that was narrowed, or a "
              "choice that was renamed");
}

child_outcome params_rejected(check_context& ctx) {
  const plugin_descriptor& d = ctx.plugin().descriptor();
  std::vector<std::string> problems;
  if (d.params.empty()) {
    try {
      ctx.validate_params(json{{"unknown", 1}});
      problems.emplace_back("the host accepted a parameter for a plugin that declares none");
    } catch (const runtime::user_error&) {
    }
  }
  for (const param_spec& p : d.params) {
    const std::string pointer = fmt::format("/params/{}", p.name);
    for (const json& value : values_refused_by_schema(p)) {
      try {
        ctx.validate_params(json{{p.name, value}});
        problems.push_back(fmt::format("the host accepted {}", with(p.name, value)));
      } catch (const runtime::user_error& e) {
        if (std::string_view(e.what()).find(pointer) == std::string_view::npos)
          problems.push_back(fmt::format("{} was refused, but the error does not name {}: {}", with(p.name, value),
                                         pointer, e.what()));
      }
    }
    if (p.type != param_type::array && p.type != param_type::object) continue;
    for (const json& value : p.type == param_type::array ? malformed_arrays() : malformed_objects()) {
      // The defaults with this one value in place: the host would hold it (its type is right) and
      // leave it to the plugin, but an environment's factory already runs while the host checks a
      // manifest, so the host is not asked here.
      json params = ctx.params();
      params[p.name] = value;
      try {
        static_cast<void>(create_with_factory(ctx, params));
      } catch (const std::invalid_argument& e) {
        if (text_of(e.what()).empty())
          problems.push_back(
              fmt::format("with {} the factory threw std::invalid_argument with no message", with(p.name, value)));
      } catch (const std::exception& e) {
        problems.push_back(fmt::format("with {} the factory threw {}", with(p.name, value), describe_exception(e)));
      }
    }
  }
  if (problems.empty()) return pass();
  return fail(
      "a value the schema cannot hold (wrong type, out of range, not a choice) is refused by the host with "
      "an error naming the parameter, and an array or object the plugin cannot use is refused by its factory "
      "with std::invalid_argument",
      first_few(problems, 6),
      "array and object parameters are left to the plugin: read them with checks and throw std::invalid_argument "
      "with a sentence naming the parameter, rather than letting nlohmann::json's own exceptions out");
}

child_outcome params_bounds(check_context& ctx) {
  const plugin_descriptor& d = ctx.plugin().descriptor();
  std::vector<std::string> problems;
  std::uint64_t seed = 1;
  for (const param_spec& p : d.params) {
    for (const json& value : edge_values(p)) {
      const std::string shown = with(p.name, value);
      json params;
      try {
        params = ctx.params(json{{p.name, value}});
      } catch (const runtime::user_error& e) {
        // An environment's factory runs while the host checks a manifest, so what the factory
        // refuses the host refuses too; the factory is then asked directly, to see how it refuses.
        if (d.kind != plugin_kind::environment || e.id() != "plugin.exception") {
          problems.push_back(fmt::format("the host refuses {}, which the schema allows: {}", shown, e.what()));
          continue;
        }
        params = ctx.params();
        params[p.name] = value;
      }
      try {
        if (!create_with_factory(ctx, params)) {
          problems.push_back(fmt::format("with {} the factory returned no object", shown));
          continue;
        }
      } catch (const std::invalid_argument& e) {
        if (text_of(e.what()).empty())
          problems.push_back(fmt::format("with {} the factory threw std::invalid_argument with no message", shown));
        continue; // refused with a reason: a combination the schema cannot express
      } catch (const std::exception& e) {
        problems.push_back(fmt::format("with {} the factory threw {}", shown, describe_exception(e)));
        continue;
      }
      try {
        make_workload(ctx, params, seed++)->advance(200);
      } catch (const std::exception& e) {
        problems.push_back(
            fmt::format("with {} the plugin was made, then failed in use: {}", shown, describe_exception(e)));
      }
    }
  }
  if (problems.empty()) return pass();
  return fail("at each bound of its ranges and each of its choices the plugin is made and works, or its factory "
              "refuses the value with std::invalid_argument and a reason",
              first_few(problems, 6),
              "a declared bound the code cannot handle: narrow the range in the schema, or refuse the value in the "
              "factory with std::invalid_argument");
}

child_outcome lifecycle_leak(check_context& ctx) {
  const json params = ctx.params();
  constexpr int warm_up = 10;
  constexpr int batch = 100;
  constexpr std::int64_t steps = 50;
  // A leak grows the heap by the same amount in every cycle; lazily built statics and allocator
  // caches settle during the warm-up. Below this many bytes a cycle, growth is noise.
  constexpr std::size_t tolerated_per_cycle = 16;
  std::uint64_t seed = 1;
  const auto cycles = [&](int n) {
    for (int i = 0; i < n; ++i)
      make_workload(ctx, params, seed++)->advance(steps);
  };
  cycles(warm_up);
  const std::size_t start = bytes_in_use();
  cycles(batch);
  const std::size_t middle = bytes_in_use();
  cycles(batch);
  const std::size_t end = bytes_in_use();
  const auto grew = [](std::size_t before, std::size_t after) { return after > before ? after - before : 0; };
  const std::size_t first = grew(start, middle);
  const std::size_t second = grew(middle, end);
  if (first <= tolerated_per_cycle * batch || second <= tolerated_per_cycle * batch) return pass();
  return fail("memory in use returns to its level once an object is destroyed, cycle after cycle",
              fmt::format("memory in use grew by {} bytes over {} cycles of create, use and destroy (about {} bytes a "
                          "cycle), then by {} bytes over the next {}",
                          first, batch, first / batch, second, batch),
              "the plugin allocates for each object something that its destructor does not free: a raw new "
              "without delete, a cycle of shared_ptr, or a static container that keeps something of every object");
}

child_outcome lifecycle_independent(check_context& ctx) {
  const json params = ctx.params();
  const plugin_kind kind = ctx.plugin().kind();
  const std::int64_t steps = typical_steps(kind) / 4;
  std::uint64_t alone_a = 0;
  std::uint64_t alone_b = 0;
  if (!repeats_itself(ctx, params, 1, steps, alone_a) || !repeats_itself(ctx, params, 2, steps, alone_b))
    return skip(not_repeatable(kind));
  auto a = make_workload(ctx, params, 1);
  auto b = make_workload(ctx, params, 2);
  for (std::int64_t i = 0; i < steps; ++i) {
    a->advance(1);
    b->advance(1);
  }
  if (a->value() == alone_a && b->value() == alone_b) return pass();
  return fail("two objects used in turns behave each as if it were alone",
              fmt::format("a run from seed 1 gives digest {:016x} alone but {:016x} when a second object (seed 2) is "
                          "used in turns with it",
                          alone_a, a->value()),
              "the objects share mutable state: a static or global variable such as a shared random generator, a "
              "cache or a counter, so that using one changes what the other does");
}

child_outcome lifecycle_threads(check_context& ctx) {
  const json params = ctx.params();
  const plugin_kind kind = ctx.plugin().kind();
  const std::int64_t steps = typical_steps(kind);
  constexpr std::size_t threads = 4;
  // The threads create their objects at once, then go through the run in stages in step with
  // each other: however the scheduler runs them, each stage of one thread falls between stages of
  // the others, so state they share cannot go unnoticed.
  constexpr std::int64_t stages = 20;
  std::array<std::uint64_t, threads> alone{};
  for (std::size_t i = 0; i < threads; ++i)
    if (!repeats_itself(ctx, params, 10 + i, steps / stages * stages, alone[i])) return skip(not_repeatable(kind));

  std::array<std::uint64_t, threads> together{};
  std::array<std::string, threads> errors;
  std::barrier<> stage(threads);
  {
    std::vector<std::jthread> pool;
    for (std::size_t i = 0; i < threads; ++i) {
      pool.emplace_back([&, i] {
        std::unique_ptr<workload> w;
        for (std::int64_t k = 0; k <= stages; ++k) {
          stage.arrive_and_wait();
          if (!errors[i].empty()) continue; // keeps arriving, so that the others are not left waiting
          try {
            if (k == 0)
              w = make_workload(ctx, params, 10 + i);
            else
              w->advance(steps / stages);
          } catch (const std::exception& e) {
            errors[i] = describe_exception(e);
          }
        }
        if (w) together[i] = w->value();
      });
    }
  }
  for (std::size_t i = 0; i < threads; ++i) {
    if (!errors[i].empty())
      return fail("objects used at the same time from different threads behave each as if it were alone",
                  fmt::format("thread {} of {} failed: {}", i + 1, threads, errors[i]),
                  "the plugin keeps state shared between objects without synchronisation");
    if (together[i] != alone[i])
      return fail("objects used at the same time from different threads behave each as if it were alone",
                  fmt::format("thread {} of {} (seed {}) gives digest {:016x}, but the same run alone gives {:016x}",
                              i + 1, threads, 10 + i, together[i], alone[i]),
                  "the objects share mutable state without synchronisation: a static or global variable such as a "
                  "shared random generator or cache, which the threads race for");
  }
  return pass();
}

} // namespace imrl::conformance::detail
