#pragma once
/// Reads a factory's parameters against the plugin's own schema. The host has validated them
/// already; a factory called directly (a unit test, a static build) has not, so each value is
/// checked again, and a bad one is refused with std::invalid_argument "<plugin>: parameter '<name>'
/// ..." saying what it must be.

#include <imrl/plugin.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

namespace imrl {

class param_reader {
public:
  /// `plugin` starts every message; `params` must outlive the reader.
  param_reader(std::string_view plugin, std::span<const param_spec> schema, const nlohmann::json& params)
      : plugin_(plugin), schema_(schema), params_(params) {
    if (!params.is_object()) reject("parameters must be a JSON object, not " + params.dump());
  }

  /// An integer inside the schema's range.
  [[nodiscard]] std::int64_t integer(const char* name) const {
    const auto& value = param(name);
    if (!value.is_number_integer())
      reject("parameter '" + std::string(name) + "' must be an integer, not " + value.dump());
    const param_spec& entry = schema_entry(name);
    if (value.is_number_unsigned() &&
        value.get<std::uint64_t>() > std::uint64_t{std::numeric_limits<std::int64_t>::max()})
      reject("parameter '" + std::string(name) + "' is " + value.dump() + ", too large");
    const auto v = value.get<std::int64_t>();
    const std::string low = std::to_string(static_cast<std::int64_t>(entry.min));
    if (entry.max == unbounded && static_cast<double>(v) < entry.min)
      reject("parameter '" + std::string(name) + "' is " + std::to_string(v) + "; it must be at least " + low);
    if (static_cast<double>(v) < entry.min || static_cast<double>(v) > entry.max)
      reject("parameter '" + std::string(name) + "' is " + std::to_string(v) + ", outside [" + low + ", " +
             std::to_string(static_cast<std::int64_t>(entry.max)) + "]");
    return v;
  }

  /// An integer whose schema range lies inside int32 (which integer() checks).
  [[nodiscard]] std::int32_t small_integer(const char* name) const {
    return static_cast<std::int32_t>(integer(name));
  }

  [[nodiscard]] double real(const char* name) const {
    const auto& value = param(name);
    if (!value.is_number())
      reject("parameter '" + std::string(name) + "' must be a number, not " + value.dump());
    return value.get<double>();
  }

  [[nodiscard]] bool boolean(const char* name) const {
    const auto& value = param(name);
    if (!value.is_boolean())
      reject("parameter '" + std::string(name) + "' must be true or false, not " + value.dump());
    return value.get<bool>();
  }

  /// The index of the value among the parameter's '|'-separated choices.
  [[nodiscard]] std::uint8_t choice(const char* name) const {
    const auto& value = param(name);
    const std::string_view choices = schema_entry(name).choices;
    if (value.is_string()) {
      const auto& text = value.get_ref<const std::string&>();
      std::uint8_t index = 0;
      for (std::size_t begin = 0;; ++index) {
        const std::size_t end = std::min(choices.find('|', begin), choices.size());
        if (choices.substr(begin, end - begin) == text) return index;
        if (end == choices.size()) break;
        begin = end + 1;
      }
    }
    reject("parameter '" + std::string(name) + "' is " + value.dump() + "; expected one of " + std::string(choices));
  }

  /// Refuses the parameters with `message`, after the plugin's name.
  [[noreturn]] void reject(const std::string& message) const {
    throw std::invalid_argument(std::string(plugin_) + ": " + message);
  }

private:
  [[nodiscard]] const nlohmann::json& param(const char* name) const {
    const auto it = params_.find(name);
    if (it == params_.end()) reject("parameter '" + std::string(name) + "' is missing");
    return *it;
  }

  [[nodiscard]] const param_spec& schema_entry(std::string_view name) const {
    return *std::find_if(schema_.begin(), schema_.end(), [name](const param_spec& p) { return name == p.name; });
  }

  std::string_view plugin_;
  std::span<const param_spec> schema_;
  const nlohmann::json& params_;
};

} // namespace imrl
