#pragma once
/// The plugin descriptor, the build fingerprint and the export macro: the whole contract between a
/// plugin library and the host. A plugin library exports one symbol, `imrl_plugin_entry`, that
/// returns a pointer to its descriptor.

#include <imrl/environment.hpp>
#include <imrl/learner.hpp>
#include <imrl/motivation.hpp>
#include <imrl/version.hpp>

#include <boost/dll/alias.hpp>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <limits>
#include <memory>
#include <span>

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

enum class plugin_kind : std::uint32_t { environment = 1, learner = 2, motivation = 3 };

enum class param_type : std::uint32_t {
  real,    ///< JSON number; checked against [min, max]
  integer, ///< JSON integer; checked against [min, max]
  boolean, ///< JSON true/false
  string,  ///< JSON string; when `choices` is set, one of them
  array,   ///< JSON array, checked by the plugin itself
};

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
  const char* unit = "";       ///< e.g. "steps", "cells"; "" when unitless
  const char* description = "";
};

/// Factories receive the validated parameters with every default filled in. They report bad
/// combinations by throwing std::invalid_argument with a sentence a user can act on.
using environment_factory = std::unique_ptr<environment> (*)(const nlohmann::json& params);
using learner_factory = std::unique_ptr<learner> (*)(const nlohmann::json& params, const learner_context& ctx);
using motivation_factory = std::unique_ptr<motivation> (*)(const nlohmann::json& params,
                                                           const motivation_context& ctx);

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
