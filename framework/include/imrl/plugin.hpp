#pragma once
/// The plugin descriptor, the build fingerprint and the export macro: the whole contract between a
/// plugin library and the host. A plugin library exports one symbol, `imrl_plugin_entry`, that
/// returns a pointer to its descriptor.

#include <imrl/environment.hpp>
#include <imrl/learner.hpp>
#include <imrl/motivation.hpp>
#include <imrl/representation.hpp>
#include <imrl/version.hpp>

#include <boost/dll/alias.hpp>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <string_view>

namespace imrl {

/// The name of the exported entry symbol (a Boost.DLL alias).
inline constexpr const char* plugin_entry_symbol = "imrl_plugin_entry";

// The fingerprint's fields are derived from the compiler's own macros, so a plugin and a host
// agree exactly when they were built with types of the same layout.
#if defined(__clang__)
#define IMRL_FINGERPRINT_COMPILER "clang-" IMRL_STRINGIFY(__clang_major__)
#elif defined(__GNUC__)
#define IMRL_FINGERPRINT_COMPILER "gcc-" IMRL_STRINGIFY(__GNUC__)
#else
#define IMRL_FINGERPRINT_COMPILER "unknown"
#endif
#if defined(_GLIBCXX_RELEASE)
#define IMRL_FINGERPRINT_STDLIB                                                                    \
  "libstdc++-" IMRL_STRINGIFY(_GLIBCXX_RELEASE) "-cxx11abi" IMRL_STRINGIFY(_GLIBCXX_USE_CXX11_ABI)
#elif defined(_LIBCPP_VERSION)
#define IMRL_FINGERPRINT_STDLIB "libc++-" IMRL_STRINGIFY(_LIBCPP_VERSION)
#else
#define IMRL_FINGERPRINT_STDLIB "unknown"
#endif

/// Plain C layout, read by the host before it trusts anything else in the descriptor.
struct build_fingerprint {
  const char* compiler;     ///< e.g. "gcc-12"
  const char* stdlib;       ///< e.g. "libstdc++-12-cxx11abi1"
  const char* cxx_standard; ///< value of __cplusplus, e.g. "202002"
  const char* json_abi;     ///< nlohmann-json version, e.g. "3.11.2"
};

/// The fingerprint of the translation unit that evaluates it: the host's and each plugin's.
inline constexpr build_fingerprint this_build_fingerprint{
    IMRL_FINGERPRINT_COMPILER, IMRL_FINGERPRINT_STDLIB, IMRL_STRINGIFY(__cplusplus),
    IMRL_STRINGIFY(NLOHMANN_JSON_VERSION_MAJOR) "." IMRL_STRINGIFY(
        NLOHMANN_JSON_VERSION_MINOR) "." IMRL_STRINGIFY(NLOHMANN_JSON_VERSION_PATCH)};

enum class plugin_kind : std::uint32_t { environment = 1, learner = 2, motivation = 3, representation = 4 };

/// The kind as manifests, listings and messages name it.
[[nodiscard]] constexpr std::string_view to_string(plugin_kind kind) noexcept {
  switch (kind) {
  case plugin_kind::environment: return "environment";
  case plugin_kind::learner: return "learner";
  case plugin_kind::motivation: return "motivation";
  case plugin_kind::representation: return "representation";
  }
  return "unknown";
}

enum class param_type : std::uint32_t {
  real,    ///< JSON number; checked against [min, max]
  integer, ///< JSON integer; checked against [min, max]
  boolean, ///< JSON true/false
  string,  ///< JSON string; when `choices` is set, one of them
  array,   ///< JSON array, checked by the plugin itself
  object,  ///< JSON object, checked by the plugin itself (ABI 1.1)
};

/// The type as `imrl describe` and the schema's documentation name it.
[[nodiscard]] constexpr std::string_view to_string(param_type type) noexcept {
  switch (type) {
  case param_type::real: return "real";
  case param_type::integer: return "integer";
  case param_type::boolean: return "boolean";
  case param_type::string: return "string";
  case param_type::array: return "array";
  case param_type::object: return "object";
  }
  return "unknown";
}

inline constexpr double unbounded = std::numeric_limits<double>::infinity();

/// One parameter of a plugin. The host validates a manifest's params against these before any
/// plugin code runs, fills in defaults, and hands the plugin a complete, valid JSON object.
struct param_spec {
  const char* name;
  param_type type;
  const char* default_json;    ///< the default as JSON text, e.g. "0.1", "true", "\"state\""
  double min = -unbounded;     ///< inclusive, for real and integer
  double max = unbounded;      ///< inclusive, for real and integer
  const char* choices = "";    ///< for string: allowed values separated by '|', or "" for any
  /// e.g. "steps", "cells"; "" when unitless. "path" on a string: a file or folder; a relative
  /// value that names one beside the manifest reaches the factory as an absolute path.
  const char* unit = "";
  const char* description = "";
};

/// Factories receive the validated parameters with every default filled in. They report bad
/// combinations by throwing std::invalid_argument with a sentence a user can act on.
using environment_factory = std::unique_ptr<environment> (*)(const nlohmann::json& params);
using learner_factory = std::unique_ptr<learner> (*)(const nlohmann::json& params, const learner_context& ctx);
using motivation_factory = std::unique_ptr<motivation> (*)(const nlohmann::json& params,
                                                           const motivation_context& ctx);
using representation_factory = std::unique_ptr<representation> (*)(const nlohmann::json& params,
                                                                   const representation_context& ctx);

/// What a plugin library says about itself. The first three fields keep their place in every ABI
/// version; the host reads them before any other.
struct plugin_descriptor {
  std::uint32_t abi_major = IMRL_ABI_MAJOR;
  std::uint32_t abi_minor = IMRL_ABI_MINOR;
  build_fingerprint fingerprint = this_build_fingerprint;

  plugin_kind kind{};
  const char* id = "";      ///< "namespace/name-vN": lowercase letters, digits, '-', '_'
  const char* version = ""; ///< semantic version of this implementation, e.g. "1.0.0"
  const char* summary = ""; ///< one line
  std::span<const param_spec> params;
  /// Capabilities this plugin offers to the others in an experiment (e.g. predictor_capability).
  std::span<const char* const> provides;
  /// Capabilities some other plugin of the experiment must provide, else the manifest is refused.
  std::span<const char* const> needs;

  /// Exactly the one matching `kind` is set.
  environment_factory make_environment = nullptr;
  learner_factory make_learner = nullptr;
  motivation_factory make_motivation = nullptr;

  // ABI 1.1. The host reads these only from a plugin of minor >= 1; for a 1.0 plugin it takes the
  // defaults, which describe every 1.0 plugin: it reads state ids, and a world yields state ids and
  // dense features.
  /// Learners, signals and representations: the observation_parts it can work with; the
  /// experiment is refused unless what it is given holds at least one of them (none: it reads no
  /// observation, e.g. extrinsic reward only). A signal is given both the world's observation and
  /// the layer's output (transition::world_obs and obs) and may read either.
  std::uint32_t reads = observation_parts::state_ids;
  /// Environments and representations: the observation_parts every observation it gives holds.
  std::uint32_t yields = observation_parts::state_ids | observation_parts::dense_features;
  representation_factory make_representation = nullptr;
};

} // namespace imrl

/// Exports `descriptor` (an imrl::plugin_descriptor with static storage) as this library's entry.
/// Use once per plugin library, at global namespace scope. With hidden visibility (what
/// imrl_add_plugin sets) the alias is the library's only exported symbol.
#define IMRL_PLUGIN(descriptor)                                                                    \
  namespace imrl_plugin_entry_detail {                                                             \
  namespace {                                                                                      \
  const ::imrl::plugin_descriptor* entry() { return &(descriptor); }                               \
  }                                                                                                \
  }                                                                                                \
  BOOST_DLL_ALIAS(imrl_plugin_entry_detail::entry, imrl_plugin_entry)
