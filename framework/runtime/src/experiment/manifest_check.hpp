#pragma once
/// Checking manifest values and saying where a bad one is.

#include <imrl/plugin.hpp>
#include <imrl/runtime/manifest.hpp>

#include <nlohmann/json.hpp>

#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace imrl::runtime {

/// A value as "found ..." shows it: scalars as JSON (long strings shortened), containers by kind.
[[nodiscard]] std::string describe_value(const nlohmann::json& value);

/// Reports manifest errors naming the file, the line and the JSON pointer of the bad value.
///
/// A variant is checked as the base merged with its patch. A value the patch holds is reported
/// where the patch has it (/variants/<name>/...); any other comes from the base and is reported
/// where the base has it, marked "(in variant '<name>')". A point of a sweep is checked as that
/// document with the point's values set: a value a point sets is reported where the sweep lists it
/// (/sweep/<pointer>/<index>), marked with the point's variant name, as is any other value.
class manifest_checker {
public:
  using json = nlohmann::json;
  using json_pointer = json::json_pointer;

  /// `source` must outlive the checker.
  explicit manifest_checker(const manifest_source& source) : source_(&source) {}

  /// A checker for the merged document of variant `name`; `patch` must outlive it.
  [[nodiscard]] manifest_checker for_variant(std::string name, const json& patch) const;

  /// This checker for variant `name`, a point of a sweep: each pair of `sources` is a pointer the
  /// point sets and where the sweep lists its value.
  [[nodiscard]] manifest_checker for_point(std::string name,
                                           std::vector<std::pair<json_pointer, json_pointer>> sources) const;

  /// "file:line: pointer: " for the value at `where` of the checked document (the line of its
  /// nearest enclosing value that the text holds; no line when the text holds none).
  [[nodiscard]] std::string location(const json_pointer& where) const;

  /// Throws user_error `id` with location(where) followed by `message`.
  [[noreturn]] void fail(const std::string& id, const json_pointer& where, std::string_view message) const;

  /// Refuses the first key of `object` that is not in `known` (manifest.unknown_key): the message
  /// is `what` followed by "did you mean" for a near miss, else by the known keys.
  void check_keys(const json& object, const json_pointer& where, std::span<const std::string> known,
                  std::string_view what) const;

  /// `value` checked against `spec`'s type, range and choices (manifest.type, manifest.range,
  /// manifest.choice), normalised: for an integer spec a real with no fractional part becomes an
  /// integer, for a real spec an integer becomes a real.
  [[nodiscard]] json checked_value(const param_spec& spec, const json& value, const json_pointer& where) const;

private:
  const manifest_source* source_;
  std::string variant_; ///< the key of the patch in /variants
  const json* patch_ = nullptr;
  std::string shown_name_; ///< the variant's name in messages: variant_, or a sweep point's name
  std::vector<std::pair<json_pointer, json_pointer>> point_sources_;
};

} // namespace imrl::runtime
