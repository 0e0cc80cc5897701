#include "json_convert.hpp"

#include <string>

namespace py = pybind11;

namespace imrl::python {

py::object to_python(const nlohmann::json& value) {
  switch (value.type()) {
  case nlohmann::json::value_t::null:
    return py::none();
  case nlohmann::json::value_t::boolean:
    return py::bool_(value.get<bool>());
  case nlohmann::json::value_t::number_integer:
    return py::int_(value.get<std::int64_t>());
  case nlohmann::json::value_t::number_unsigned:
    return py::int_(value.get<std::uint64_t>());
  case nlohmann::json::value_t::number_float:
    return py::float_(value.get<double>());
  case nlohmann::json::value_t::string:
    return py::str(value.get_ref<const std::string&>());
  case nlohmann::json::value_t::array: {
    py::list list;
    for (const auto& item : value)
      list.append(to_python(item));
    return list;
  }
  case nlohmann::json::value_t::object: {
    py::dict dict;
    for (const auto& [key, item] : value.items())
      dict[py::str(key)] = to_python(item);
    return dict;
  }
  case nlohmann::json::value_t::binary:
  case nlohmann::json::value_t::discarded:
    break;
  }
  return py::none();
}

nlohmann::json to_json(py::handle value, std::string_view where) {
  if (value.is_none()) return nullptr;
  if (py::isinstance<py::bool_>(value)) return value.cast<bool>();
  if (py::isinstance<py::int_>(value)) {
    if (value.cast<py::int_>() < py::int_(0)) return value.cast<std::int64_t>();
    return value.cast<std::uint64_t>();
  }
  if (py::isinstance<py::float_>(value)) return value.cast<double>();
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value)) {
    auto array = nlohmann::json::array();
    std::size_t i = 0;
    for (py::handle item : value)
      array.push_back(to_json(item, std::string(where) + "[" + std::to_string(i++) + "]"));
    return array;
  }
  if (py::isinstance<py::dict>(value)) {
    auto object = nlohmann::json::object();
    for (auto [key, item] : value.cast<py::dict>()) {
      if (!py::isinstance<py::str>(key))
        throw py::type_error(std::string(where) + ": a key must be a string, not " + py::repr(key).cast<std::string>());
      const auto name = key.cast<std::string>();
      object[name] = to_json(item, std::string(where) + "." + name);
    }
    return object;
  }
  // numpy scalars and anything else that is a number in disguise
  if (py::hasattr(value, "__index__")) return to_json(py::int_(py::reinterpret_borrow<py::object>(value)), where);
  if (py::hasattr(value, "__float__")) return py::float_(py::reinterpret_borrow<py::object>(value)).cast<double>();
  throw py::type_error(std::string(where) + ": " + py::repr(value).cast<std::string>() +
                       " is not a JSON value (None, bool, int, float, str, list or dict)");
}

} // namespace imrl::python
