#include "world.hpp"

#include "json_convert.hpp"

#include <imrl/random.hpp>

#include <cstring>
#include <stdexcept>

namespace py = pybind11;

namespace imrl::python {

world::world(std::shared_ptr<environment> env, std::string id, std::optional<layer_request> layer)
    : env_(std::move(env)), id_(std::move(id)), request_(std::move(layer)) {
  const environment_spec& s = env_->spec();
  for (const std::string& name : s.events)
    event_names_.emplace_back(name);
  has_states_ = s.state_count > 0;
  if (!request_) return;
  // Until a seeded reset, the layer is the one reset(seed=0) would create.
  make_layer(0);
  const encoding_spec& e = layer_->spec();
  view_ = !e.features.empty()     ? view::features
          : e.sparse_features > 0 ? view::sparse
          : e.state_count > 0     ? view::state
                                  : throw runtime::plugin_error(std::string(request_->plugin->id()), "spec",
                                                                "yields no state ids, dense features or sparse features");
  has_states_ = e.state_count > 0;
  has_active_ = e.sparse_features > 0;
}

environment& world::live() const {
  if (!env_) throw std::runtime_error(id_ + ": the world is closed");
  return *env_;
}

const environment_spec& world::spec() const { return live().spec(); }

std::optional<std::string> world::representation_id() const {
  if (!request_) return std::nullopt;
  return std::string(request_->plugin->id());
}

const encoding_spec* world::encoding() const {
  live();
  return layer_ ? &layer_->spec() : nullptr;
}

py::object world::representation_report() const {
  live();
  if (!layer_) return py::none();
  return to_python(runtime::guarded(request_->plugin->id(), "report", -1, [&] { return layer_->report(); }));
}

void world::make_layer(std::uint64_t seed) {
  layer_ = request_->plugin->make_representation(
      request_->params, representation_context{env_->spec(), derive_seed(seed, "representation")});
  const encoding_spec& e = layer_->spec();
  encoded_.emplace(e.state_count, e.features.size(), e.sparse_features);
}

py::object world::observation_value(const observation& obs) const {
  switch (view_) {
  case view::features:
    break;
  case view::state:
    return py::int_(obs.state);
  case view::sparse: {
    const feature_index size = layer_->spec().sparse_features;
    py::array_t<std::int8_t> vector(static_cast<py::ssize_t>(size));
    std::int8_t* bits = vector.mutable_data();
    std::memset(bits, 0, size);
    for (const feature_index i : obs.active)
      bits[i] = 1;
    return vector;
  }
  }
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
  if (has_active_) {
    py::array_t<std::int64_t> active(static_cast<py::ssize_t>(obs.active.size()));
    std::int64_t* out = active.mutable_data();
    for (const feature_index index : obs.active)
      *out++ = index;
    d[active_key_] = std::move(active);
  }
  return d;
}

std::pair<py::object, py::object> world::seen(const observation& obs, event_set events) {
  if (!layer_) return {observation_value(obs), info(obs, events)};
  const std::string_view layer_id = request_->plugin->id();
  // Checked as the runner checks it: an index beyond the space would be written outside the
  // observation's vector.
  const observation encoded = encoded_->hold(
      runtime::guarded(layer_id, "encode", -1, [&] { return layer_->encode(obs); }), layer_id, "encode", -1);
  return {observation_value(encoded), info(encoded, events)};
}

py::tuple world::reset(std::optional<std::uint64_t> seed) {
  environment& e = live();
  phase_ = phase::before_reset;
  const observation obs = e.reset(seed);
  if (seed && request_) make_layer(*seed);
  auto [value, details] = seen(obs, {});
  phase_ = phase::running;
  py::tuple result(2);
  PyTuple_SET_ITEM(result.ptr(), 0, value.release().ptr());
  PyTuple_SET_ITEM(result.ptr(), 1, details.release().ptr());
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
  auto [value, details] = seen(r.obs, r.events);
  py::tuple result(5);
  PyTuple_SET_ITEM(result.ptr(), 0, value.release().ptr());
  PyTuple_SET_ITEM(result.ptr(), 1, PyFloat_FromDouble(r.reward_ext));
  PyTuple_SET_ITEM(result.ptr(), 2, py::bool_(r.terminated).release().ptr());
  PyTuple_SET_ITEM(result.ptr(), 3, py::bool_(r.truncated).release().ptr());
  PyTuple_SET_ITEM(result.ptr(), 4, details.release().ptr());
  return result;
}

} // namespace imrl::python
