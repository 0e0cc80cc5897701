#pragma once
/// JSON values to and from Python objects, as Python's json module maps them.

#include <nlohmann/json.hpp>
#include <pybind11/pybind11.h>

#include <string_view>

namespace imrl::python {

[[nodiscard]] pybind11::object to_python(const nlohmann::json& value);

/// `value` as JSON: None, bool, int, float, str, and lists, tuples and dicts (string keys) of
/// them. Throws TypeError naming `where` for anything else.
[[nodiscard]] nlohmann::json to_json(pybind11::handle value, std::string_view where);

} // namespace imrl::python
