// _imrl: the extension module under the `imrl` package. It wires the registry to Python: plugin
// listings and descriptions as Python objects, and world plugins as World objects; everything
// Gymnasium-shaped around them is Python (imrl/_world.py, imrl/_spaces.py).
#include "json_convert.hpp"
#include "world.hpp"

#include <imrl/registry/registry.hpp>
#include <imrl/runtime/errors.hpp>
#include <imrl/runtime/manifest.hpp>

#include <fmt/format.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <algorithm>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace py = pybind11;

namespace imrl::python {

namespace {

py::list strings(std::span<const char* const> items) {
  py::list list;
  for (const char* item : items)
    list.append(py::str(item));
  return list;
}

/// The plugins of one search path, for the package's plugins(), describe() and make().
class plugin_registry {
public:
  explicit plugin_registry(const std::filesystem::path& builtin_dir)
      : registry_(registry::registry::default_search_path(builtin_dir)) {}

  py::object plugins() { return to_python(registry::to_json(registry_.scan())); }

  py::dict describe(const std::string& id) {
    const auto plugin = registry_.resolve(id);
    const plugin_descriptor& d = plugin->descriptor();
    py::list params;
    for (const param_spec& p : d.params) {
      py::dict param;
      param["name"] = p.name;
      param["type"] = to_string(p.type);
      param["default"] = to_python(nlohmann::json::parse(p.default_json));
      param["min"] = p.min;
      param["max"] = p.max;
      py::list choices;
      for (std::string_view rest = p.choices; !rest.empty();) {
        const std::size_t bar = std::min(rest.find('|'), rest.size());
        choices.append(py::str(std::string(rest.substr(0, bar))));
        rest = bar < rest.size() ? rest.substr(bar + 1) : std::string_view{};
      }
      param["choices"] = choices;
      param["unit"] = p.unit;
      param["description"] = p.description;
      params.append(param);
    }
    py::dict out;
    out["id"] = d.id;
    out["kind"] = to_string(d.kind);
    out["version"] = d.version;
    out["summary"] = d.summary;
    out["path"] = plugin->path();
    out["provides"] = strings(d.provides);
    out["needs"] = strings(d.needs);
    out["params"] = params;
    out["text"] = registry::format_parameters(d);
    return out;
  }

  /// A new world of plugin `id`, its parameters `given` completed with the schema's defaults; with
  /// `layer_id`, its observations pass through that representation, of parameters `layer_given`.
  world make_world(const std::string& id, const py::dict& given, const std::optional<std::string>& layer_id,
                   const py::dict& layer_given) {
    const auto plugin = registry_.resolve(id);
    std::optional<layer_request> layer;
    if (layer_id) {
      auto layer_plugin = registry_.resolve(*layer_id);
      nlohmann::json layer_params = complete_params(layer_plugin->descriptor(), layer_given);
      // The manifest's own check, in its words; a plugin of another kind is refused by the loader.
      if (layer_plugin->kind() == plugin_kind::representation) {
        if (auto problem = runtime::representation_reads_problem(*layer_id, layer_plugin->descriptor().reads, id,
                                                                 plugin->descriptor().yields))
          throw runtime::user_error("manifest.reads", *problem);
      }
      layer = layer_request{std::move(layer_plugin), std::move(layer_params)};
    }
    return world(plugin->make_environment(complete_params(plugin->descriptor(), given)), id, std::move(layer));
  }

private:
  /// `given` completed with the defaults of `d`'s schema; a name the schema lacks is refused.
  static nlohmann::json complete_params(const plugin_descriptor& d, const py::dict& given) {
    const nlohmann::json params = to_json(given, "params");
    std::vector<std::string> names;
    for (const param_spec& p : d.params)
      names.emplace_back(p.name);
    for (const auto& [key, value] : params.items()) {
      if (std::find(names.begin(), names.end(), key) != names.end()) continue;
      const auto close = registry::closest_match(key, names);
      throw runtime::user_error("python.unknown_param",
                                fmt::format("{} has no parameter '{}'; {}", d.id, key,
                                            close ? fmt::format("did you mean '{}'?", *close)
                                            : names.empty()
                                                ? std::string("it takes none")
                                                : fmt::format("its parameters are {}", fmt::join(names, ", "))));
    }
    nlohmann::json complete = nlohmann::json::object();
    for (const param_spec& p : d.params)
      complete[p.name] = params.contains(p.name) ? params[p.name] : nlohmann::json::parse(p.default_json);
    return complete;
  }

private:
  registry::registry registry_;
};

} // namespace

} // namespace imrl::python

PYBIND11_MODULE(_imrl, m) {
  using namespace imrl;
  using namespace imrl::python;
  m.doc() = "The imrl runtime under the imrl package";
  // Never destroyed: its destructor would run after the interpreter is gone.
  static const auto* error = new py::exception<runtime::user_error>(m, "Error");
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const runtime::user_error& e) {
      PyErr_SetString(error->ptr(), e.what());
    }
  });

  py::class_<plugin_registry>(m, "Registry")
      .def(py::init<std::filesystem::path>(), py::arg("builtin_dir"))
      .def("plugins", &plugin_registry::plugins)
      .def("describe", &plugin_registry::describe, py::arg("id"));

  py::class_<world>(m, "World", py::dynamic_attr(), "A world plugin with Gymnasium's reset and step")
      .def(py::init([](plugin_registry& registry, const std::string& id, const py::dict& params,
                       const std::optional<std::string>& representation, const py::dict& representation_params) {
             return registry.make_world(id, params, representation, representation_params);
           }),
           py::arg("registry"), py::arg("id"), py::arg("params"), py::arg("representation"),
           py::arg("representation_params"))
      .def_property_readonly("id", &world::id)
      .def_property_readonly("closed", &world::closed)
      .def_property_readonly("state_count", [](const world& w) { return w.spec().state_count; })
      .def_property_readonly("action_count", [](const world& w) { return w.spec().action_count; })
      .def_property_readonly("action_names", [](const world& w) { return w.spec().action_names; })
      .def_property_readonly("events", [](const world& w) { return w.spec().events; })
      .def_property_readonly("features",
                             [](const world& w) {
                               py::list features;
                               for (const feature_spec& f : w.spec().features)
                                 features.append(py::make_tuple(f.name, f.low, f.high));
                               return features;
                             })
      .def_property_readonly("representation", &world::representation_id)
      .def_property_readonly("encoding",
                             [](const world& w) -> py::object {
                               const encoding_spec* e = w.encoding();
                               if (e == nullptr) return py::none();
                               py::list features;
                               for (const feature_spec& f : e->features)
                                 features.append(py::make_tuple(f.name, f.low, f.high));
                               py::dict d;
                               d["state_count"] = e->state_count;
                               d["features"] = features;
                               d["sparse_features"] = e->sparse_features;
                               return d;
                             })
      .def("representation_report", &world::representation_report,
           "What the representation has learned (its report()) as a dict; None without one")
      .def("_reset", &world::reset, py::arg("seed"))
      .def("step", &world::step, py::arg("action"),
           "Applies an action: (observation, reward, terminated, truncated, info)")
      .def("_close", &world::close);
}
