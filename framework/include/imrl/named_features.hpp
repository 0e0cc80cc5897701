#pragma once
/// The world's features a layer reads, chosen by name in a parameter (`"features": ["x", "y"]`,
/// or [] for all of them), each with the finite bounds the layer scales it by.

#include <imrl/environment.hpp>
#include <imrl/param_reader.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace imrl {

/// A world feature the layer reads: its place in the observation and its bounds.
struct named_feature {
  std::size_t index;
  double low;
  double high;
};

/// The names in parameter `name` (a JSON array of strings); refused through `read` otherwise.
inline std::vector<std::string> feature_names(const param_reader& read, const char* name,
                                              const nlohmann::json& value) {
  const std::string what = "parameter '" + std::string(name) + "' must be an array of feature names";
  if (!value.is_array()) read.reject(what + ", not " + value.dump());
  std::vector<std::string> names;
  for (const auto& item : value) {
    if (!item.is_string()) read.reject(what + ", but holds " + item.dump());
    names.push_back(item.get<std::string>());
  }
  return names;
}

/// The features of `env` called `names`, in that order; every feature of `env` when `names` is empty,
/// and then `names` is filled with theirs. Each must be listed once, exist, and have finite bounds
/// with low < high. Throws std::invalid_argument "<plugin>: ..." otherwise: `purpose` completes
/// "the world declares no features to ...", and `bounds_needed` says why a feature's bounds do not
/// serve (it follows "feature 'x' has bounds [a, b]; ").
inline std::vector<named_feature> named_bounded_features(const environment_spec& env, std::vector<std::string>& names,
                                                         std::string_view plugin, std::string_view purpose,
                                                         std::string_view bounds_needed) {
  const auto reject = [plugin](const std::string& message) {
    throw std::invalid_argument(std::string(plugin) + ": " + message);
  };
  if (names.empty())
    for (const feature_spec& f : env.features)
      names.push_back(f.name);
  if (names.empty())
    reject("the world declares no features to " + std::string(purpose) + "; give it a world with features");
  std::vector<named_feature> chosen;
  for (std::size_t k = 0; k < names.size(); ++k) {
    const std::string& name = names[k];
    const auto listed = names.begin() + static_cast<std::ptrdiff_t>(k);
    if (std::find(names.begin(), listed, name) != listed)
      reject("feature '" + name + "' is listed twice in 'features'; list each once");
    const auto it =
        std::find_if(env.features.begin(), env.features.end(), [&](const feature_spec& f) { return f.name == name; });
    if (it == env.features.end()) reject("the world has no feature '" + name + "'; 'features' must name the world's features");
    if (!std::isfinite(it->low) || !std::isfinite(it->high) || !(it->high > it->low))
      reject("feature '" + name + "' has bounds [" + std::to_string(it->low) + ", " + std::to_string(it->high) +
             "]; " + std::string(bounds_needed));
    chosen.push_back(named_feature{static_cast<std::size_t>(it - env.features.begin()), it->low, it->high});
  }
  return chosen;
}

} // namespace imrl
