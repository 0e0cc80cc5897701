#include "world.hpp"

#include <cstring>
#include <stdexcept>

namespace py = pybind11;

namespace imrl::python {

world::world(std::shared_ptr<environment> env, std::string id) : env_(std::move(env)), id_(std::move(id)) {
  const environment_spec& s = env_->spec();
  for (const std::string& name : s.events)
    event_names_.emplace_back(name);
  has_states_ = s.state_count > 0;
}

environment& world::live() const {
  if (!env_) throw std::runtime_error(id_ + ": the world is closed");
  return *env_;
}

const environment_spec& world::spec() const { return live().spec(); }

py::object world::observation_array(const observation& obs) const {
  py::array_t<double> array(static_cast<py::ssize_t>(obs.features.size()));
  if (!obs.features.empty()) std::memcpy(array.mutable_data(), obs.features.data(), obs.features.size_bytes());
  return array;
}

py::object world::info(const observation& obs, event_set events) const {
  py::list names(events.size());
  py::ssize_t i = 0;
  events.for_each([&](event_id e) {
    if (static_cast<std::size_t>(e) >= event_names_.size())
      throw std::runtime_error(id_ + ": step() reported event " + std::to_string(e) +
                               ", which its spec does not declare");
    PyList_SET_ITEM(names.ptr(), i++, event_names_[static_cast<std::size_t>(e)].inc_ref().ptr());
  });
  py::dict d;
  d[events_key_] = std::move(names);
  if (has_states_) d[state_key_] = py::int_(obs.state);
  return d;
}

py::tuple world::reset(std::optional<std::uint64_t> seed) {
  environment& e = live();
  phase_ = phase::before_reset;
  const observation obs = e.reset(seed);
  phase_ = phase::running;
  py::tuple result(2);
  PyTuple_SET_ITEM(result.ptr(), 0, observation_array(obs).release().ptr());
  PyTuple_SET_ITEM(result.ptr(), 1, info(obs, {}).release().ptr());
  return result;
}

py::tuple world::step(action_id action) {
  environment& e = live();
  if (phase_ != phase::running) {
    throw std::runtime_error(id_ + (phase_ == phase::before_reset ? ": step() before reset(); call reset() first"
                                    : phase_ == phase::terminated
                                        ? ": step() after the episode terminated; call reset() first"
                                        : ": step() after the episode was truncated; call reset() first"));
  }
  const step_result r = e.step(action);
  if (r.terminated) {
    phase_ = phase::terminated;
  } else if (r.truncated) {
    phase_ = phase::truncated;
  }
  py::tuple result(5);
  PyTuple_SET_ITEM(result.ptr(), 0, observation_array(r.obs).release().ptr());
  PyTuple_SET_ITEM(result.ptr(), 1, PyFloat_FromDouble(r.reward_ext));
  PyTuple_SET_ITEM(result.ptr(), 2, py::bool_(r.terminated).release().ptr());
  PyTuple_SET_ITEM(result.ptr(), 3, py::bool_(r.truncated).release().ptr());
  PyTuple_SET_ITEM(result.ptr(), 4, info(r.obs, r.events).release().ptr());
  return result;
}

} // namespace imrl::python
