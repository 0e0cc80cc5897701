#pragma once
// What a check works with inside its child process: the plugin (loaded on first use), its
// parameters, ways to create its objects, and the verdicts a check returns.

#include "isolation.hpp"
#include "stand_ins.hpp"

#include <imrl/conformance/suite.hpp>
#include <imrl/runtime/loader.hpp>
#include <imrl/runtime/manifest.hpp>

#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

namespace imrl::conformance::detail {

/// Whether `capability` is in `list` (a descriptor's needs or provides).
[[nodiscard]] bool lists(std::span<const char* const> list, std::string_view capability);

/// Thrown inside a check to end it with verdict skip and this reason.
class skipped : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

/// Thrown inside a check when the host refuses the parameters the suite was given (options::params):
/// the check fails with the host's message, whatever it checks.
class invalid_params : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

/// The verdicts, built where a check decides.
[[nodiscard]] child_outcome pass();
[[nodiscard]] child_outcome fail(std::string expected, std::string actual, std::string cause);
[[nodiscard]] child_outcome skip(std::string reason);

class check_context {
public:
  check_context(std::filesystem::path path, const options& opts) : path_(std::move(path)), options_(opts) {}

  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }
  [[nodiscard]] const options& opts() const noexcept { return options_; }

  /// The library's descriptor as it is, once its ABI and fingerprint have been found compatible
  /// (nothing else in it is checked). Throws skipped when the library does not get that far.
  [[nodiscard]] const plugin_descriptor& raw_descriptor();

  /// The plugin as the host loads it: every descriptor field checked. Throws skipped when the
  /// loader refuses it.
  [[nodiscard]] const runtime::loaded_plugin& plugin();

  /// The parameters the host would give the plugin: its defaults, under options::params, under
  /// `overrides`, validated and completed as a manifest's are. Throws invalid_params when the host
  /// refuses options::params, runtime::user_error when it refuses them with `overrides`, and
  /// skipped when the suite's stand-ins cannot meet the plugin's needs.
  [[nodiscard]] nlohmann::json params(const nlohmann::json& overrides = nlohmann::json::object());

  /// Validates a manifest in which the plugin has exactly `given` as its parameters; throws the
  /// host's runtime::user_error when it refuses them.
  void validate_params(const nlohmann::json& given);

  /// The environment of the manifests in which a learner's parameters are validated: the check
  /// world unless set (for a learner that needs what only other environments provide).
  void set_partner_environment(std::shared_ptr<const runtime::loaded_plugin> environment);

  /// For a learner that needs capabilities, makes the first environment on the search path that
  /// provides them all the partner environment; throws skipped when there is none. A learner that
  /// needs nothing keeps the check world.
  void prepare_learner_world();

  /// A new instance of the world a learner is checked in: the check world, or the partner
  /// environment with its default parameters.
  [[nodiscard]] std::shared_ptr<environment> make_learner_world();

  /// Whether the plugin's descriptor lists `capability` in needs (or provides).
  [[nodiscard]] bool needs(std::string_view capability);
  [[nodiscard]] bool provides(std::string_view capability);

private:
  runtime::manifest resolve(const nlohmann::json& given);

  std::filesystem::path path_;
  const options& options_;
  std::shared_ptr<void> library_;
  const plugin_descriptor* raw_ = nullptr;
  std::shared_ptr<const runtime::loaded_plugin> plugin_;
  std::shared_ptr<const runtime::loaded_plugin> partner_environment_;
  std::optional<nlohmann::json> default_params_;
  std::optional<nlohmann::json> partner_params_;
};

/// A check: runs inside the child process and returns its verdict.
using check_function = child_outcome (*)(check_context&);

} // namespace imrl::conformance::detail
