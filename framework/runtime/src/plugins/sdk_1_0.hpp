#pragma once
/// ABI 1.0 as a 1.0 plugin sees it, and the adapters through which the host uses such a plugin's
/// objects as 1.1 ones. ABI 1.1 added observation::active, which moved every field after an
/// observation in step_result and transition, and environment_spec::sparse_features, which 1.0
/// specs lack: a 1.0 plugin returns and reads those structs in their 1.0 layouts. Everything else
/// a 1.0 plugin exchanges with the host (observation references, whose 1.0 prefix is unchanged,
/// policies, predictors, contexts, which only grew trailing fields) has the same layout in both.
///
/// The classes below declare the 1.0 interfaces with their 1.0 vtables (the same slots in the same
/// order as 1.1's, with the 1.0 types); an adapter calls the plugin's object through them.

#include <imrl/plugin.hpp>

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace imrl::runtime::sdk_1_0 {

struct observation {
  state_id state = 0;
  std::span<const double> features;
};

struct step_result {
  observation obs;
  double reward_ext = 0.0;
  event_set events;
  bool terminated = false;
  bool truncated = false;
};

struct transition {
  observation obs;
  action_id action = 0;
  observation next_obs;
  double reward_ext = 0.0;
  double reward_int = 0.0;
  event_set events;
  bool terminated = false;
  bool truncated = false;
  std::int64_t step = 0;
};

struct environment_spec {
  state_id state_count = 0;
  action_id action_count = 0;
  std::vector<std::string> action_names;
  std::vector<feature_spec> features;
  std::vector<std::string> events;
};

class environment {
public:
  virtual ~environment() = default;
  [[nodiscard]] virtual const environment_spec& spec() const noexcept = 0;
  virtual observation reset(std::optional<std::uint64_t> seed) = 0;
  virtual step_result step(action_id action) = 0;
};

class learner {
public:
  virtual ~learner() = default;
  virtual void begin_episode(const observation& first) = 0;
  virtual action_id act(const observation& obs) = 0;
  virtual void observe(const transition& t) = 0;
  [[nodiscard]] virtual std::unique_ptr<policy> make_policy(const policy_request& request) const = 0;
  [[nodiscard]] virtual const predictor* get_predictor() const noexcept = 0;
  [[nodiscard]] virtual nlohmann::json report() const = 0;
};

class motivation {
public:
  virtual ~motivation() = default;
  virtual double reward(const transition& t) = 0;
  virtual void reset() = 0;
};

/// The 1.0 descriptor: 1.1's without its trailing fields.
struct plugin_descriptor {
  std::uint32_t abi_major;
  std::uint32_t abi_minor;
  build_fingerprint fingerprint;
  plugin_kind kind;
  const char* id;
  const char* version;
  const char* summary;
  std::span<const param_spec> params;
  std::span<const char* const> provides;
  std::span<const char* const> needs;
  environment_factory make_environment;
  learner_factory make_learner;
  motivation_factory make_motivation;
};

/// The host's copy of a 1.0 descriptor: its 1.0 fields, and the 1.1 fields at their defaults
/// (which say what every 1.0 plugin reads and yields).
[[nodiscard]] imrl::plugin_descriptor upgraded(const plugin_descriptor& d);

/// A 1.1 object that calls `made`, an object a 1.0 plugin's factory returned, translating what
/// the two ABIs lay out differently. The adapter owns `made`.
[[nodiscard]] std::unique_ptr<imrl::environment> adapted(std::unique_ptr<imrl::environment> made);
[[nodiscard]] std::unique_ptr<imrl::learner> adapted(std::unique_ptr<imrl::learner> made);
[[nodiscard]] std::unique_ptr<imrl::motivation> adapted(std::unique_ptr<imrl::motivation> made);

} // namespace imrl::runtime::sdk_1_0
