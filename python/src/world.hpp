#pragma once
/// A world plugin behind Gymnasium's reset/step, as the extension module's World type.

#include <imrl/environment.hpp>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace imrl::python {

class world {
public:
  world(std::shared_ptr<environment> env, std::string id);

  [[nodiscard]] const std::string& id() const noexcept { return id_; }
  [[nodiscard]] const environment_spec& spec() const;

  /// (observation, info), Gymnasium's reset; a seed restarts the world's random stream.
  pybind11::tuple reset(std::optional<std::uint64_t> seed);
  /// (observation, reward, terminated, truncated, info), Gymnasium's step. Raises RuntimeError
  /// before the first reset, after the episode ended and after close().
  pybind11::tuple step(action_id action);
  /// Releases the world; any later call but close() raises RuntimeError.
  void close() noexcept { env_.reset(); }
  [[nodiscard]] bool closed() const noexcept { return env_ == nullptr; }

private:
  environment& live() const;
  [[nodiscard]] pybind11::object observation_array(const observation& obs) const;
  [[nodiscard]] pybind11::object info(const observation& obs, event_set events) const;

  enum class phase : std::uint8_t { before_reset, running, terminated, truncated };

  std::shared_ptr<environment> env_;
  std::string id_;
  std::vector<pybind11::str> event_names_;
  pybind11::str events_key_{"events"};
  pybind11::str state_key_{"state"};
  bool has_states_ = false;
  phase phase_ = phase::before_reset;
};

} // namespace imrl::python
