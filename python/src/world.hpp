#pragma once
/// A world plugin behind Gymnasium's reset/step, as the extension module's World type; with a
/// representation, its observations pass through the layer as in a training run.

#include <imrl/environment.hpp>
#include <imrl/runtime/observation_buffer.hpp>
#include <imrl/representation.hpp>
#include <imrl/runtime/loader.hpp>

#include <nlohmann/json.hpp>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace imrl::python {

/// The layer a world's observations pass through: its plugin and complete parameters, from which
/// it is created again at each seeded reset.
struct layer_request {
  std::shared_ptr<const runtime::loaded_plugin> plugin;
  nlohmann::json params;
};

class world {
public:
  world(std::shared_ptr<environment> env, std::string id, std::optional<layer_request> layer);

  [[nodiscard]] const std::string& id() const noexcept { return id_; }
  [[nodiscard]] const environment_spec& spec() const;
  /// The representation's id; nullopt without one.
  [[nodiscard]] std::optional<std::string> representation_id() const;
  /// What the representation yields; nullptr without one.
  [[nodiscard]] const encoding_spec* encoding() const;
  /// The representation's report(), what it has learned; None without one.
  [[nodiscard]] pybind11::object representation_report() const;

  /// (observation, info), Gymnasium's reset; a seed restarts the world's random stream and creates
  /// the representation again, from derive_seed(seed, "representation").
  pybind11::tuple reset(std::optional<std::uint64_t> seed);
  /// (observation, reward, terminated, truncated, info), Gymnasium's step. Raises RuntimeError
  /// before the first reset, after the episode ended and after close().
  pybind11::tuple step(action_id action);
  /// Releases the world; any later call but close() raises RuntimeError.
  void close() noexcept {
    layer_.reset(); // before the world: it was created with the world's spec
    env_.reset();
  }
  [[nodiscard]] bool closed() const noexcept { return env_ == nullptr; }

private:
  /// What the observation is: the world's features, or the layer's dense features, active sparse
  /// features (as a 0/1 vector) or state id, the first of these it yields.
  enum class view : std::uint8_t { features, sparse, state };

  environment& live() const;
  void make_layer(std::uint64_t seed);
  /// The observation Python sees of the world's `obs`, and its info; the layer, if any, learns from it.
  [[nodiscard]] std::pair<pybind11::object, pybind11::object> seen(const observation& obs, event_set events);
  [[nodiscard]] pybind11::object observation_value(const observation& obs) const;
  [[nodiscard]] pybind11::object info(const observation& obs, event_set events) const;

  enum class phase : std::uint8_t { before_reset, running, terminated, truncated };

  std::shared_ptr<environment> env_;
  std::string id_;
  std::optional<layer_request> request_;
  std::shared_ptr<representation> layer_; // null without one
  std::optional<runtime::observation_buffer> encoded_; // the layer's last encoding, checked against its spec
  view view_ = view::features;
  std::vector<pybind11::str> event_names_;
  pybind11::str events_key_{"events"};
  pybind11::str state_key_{"state"};
  pybind11::str active_key_{"active"};
  bool has_states_ = false; // the observations that Python sees have state ids
  bool has_active_ = false; // ... active sparse features
  phase phase_ = phase::before_reset;
};

} // namespace imrl::python
