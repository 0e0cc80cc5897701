#pragma once
/// A manifest's `sweep`: lists of values for JSON pointers into the experiment, expanded into the
/// points of a grid (sweep_mode "product") or of paired lists ("zip"), each one variant over the
/// base and over each named variant.

#include "manifest_check.hpp"

#include <nlohmann/json.hpp>

#include <cstddef>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace imrl::runtime {

/// One value a point sets.
struct sweep_setting {
  nlohmann::json::json_pointer target; ///< where in the experiment
  nlohmann::json::json_pointer at;     ///< where the sweep lists the value: /sweep/<pointer>/<index>
  nlohmann::json value;
};

/// One point: a value for every swept pointer.
struct sweep_point {
  std::string name;                    ///< "tau=0.5,gamma=0.9": each pointer's label and the value's text
  nlohmann::json values;               ///< pointer (as the sweep writes it) -> value, as the sweep lists it
  std::vector<sweep_setting> settings; ///< in the order of the pointers

  /// (target, at) of each setting, for manifest_checker::for_point.
  [[nodiscard]] std::vector<std::pair<nlohmann::json::json_pointer, nlohmann::json::json_pointer>> sources() const;
};

struct sweep_plan {
  std::vector<sweep_point> points; ///< in canonical order; empty when the manifest sweeps nothing
  nlohmann::json resolved;         ///< {"sweep": ..., "sweep_mode": ...} for the resolved manifest
};

/// More points than this are refused: a sweep that size is a slip of the finger, not an experiment.
inline constexpr std::size_t max_sweep_points = 10000;

/// Reads and checks `sweep` and `sweep_mode` of the manifest `doc`; a pointer must lead into one of
/// the keys in `changeable`. Points come in a canonical order that depends only on the sweep:
/// pointers sorted as text, the first one varying slowest (product), each list in its own order.
[[nodiscard]] sweep_plan read_sweep(const nlohmann::json& doc, std::span<const std::string> changeable,
                                    const manifest_checker& check);

/// The name of `point` combined with the variant `over` ("base" for the base manifest).
[[nodiscard]] std::string point_variant_name(const std::string& over, const sweep_point& point);

/// `doc` (an experiment document: the base, or the base merged with a variant) with the point's
/// values set; a pointer that leads through something other than an object, or past the end of an
/// array, is refused (manifest.sweep) where the sweep lists it.
[[nodiscard]] nlohmann::json with_point(nlohmann::json doc, const sweep_point& point, const manifest_checker& check);

} // namespace imrl::runtime
